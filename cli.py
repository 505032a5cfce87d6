"""The ``fts-analyze`` command line: thin commands that parse options, call the library,
print or write.

Exit codes: 0 ran and (for checks) everything passed; 1 a check failed or a simulation
diverged; 2 bad input. Library errors (FtsError) become one-line messages, never tracebacks.
"""

from __future__ import annotations

import contextlib
import csv as csv_module
import json
import math
import shlex
import sys
import tempfile
import time
from datetime import datetime, timezone
from pathlib import Path
from typing import Annotated, Callable, NoReturn, Optional

import typer
from fts_analyze.cli_errors import GuardedGroup

import fts_analysis as fa
from fts_analysis import FtsError, __version__

app = typer.Typer(
    cls=GuardedGroup,  # every failure: exit 2 and one `error:` line (cli_errors.py)
    help="Check admittance controllers that use a base force/torque sensor (Ott & Nakamura).",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)

CaseArg = Annotated[str, typer.Argument(help="Case file (TOML) or preset name (see `presets`).")]
SetOpt = Annotated[
    Optional[list[str]],
    typer.Option("--set", help="Override a case key: section.key=value (TOML value). Repeatable."),
]
JsonOpt = Annotated[bool, typer.Option("--json", help="Print one JSON object instead of text.")]
StrictOpt = Annotated[bool, typer.Option(
    "--strict", help="A warned design exits 1 as a failing one does (requirements.strict).")]


@app.callback()
def _options(debug: Annotated[bool, typer.Option(
        "--debug", help="On an error, print its traceback too (accepted anywhere on the line).")]
        = False) -> None:
    """Check admittance controllers that use a base force/torque sensor (Ott & Nakamura)."""


class CliFailure(FtsError):
    """A command's own refusal: its message, the key it names and the exit code."""

    def __init__(self, message: str, key: str | None = None, code: int = 2) -> None:
        super().__init__(message, key)
        self.code = code


def fail(message: str, code: int = 2, key: str | None = None) -> NoReturn:
    """Stop the command with one ``error:`` line and ``code`` (2: bad input)."""
    raise CliFailure(message, key, code)


def _output(option: str, path: Optional[Path]):
    """The checked OutputTarget of an output option (None when not given), before any work."""
    if path is None:
        return None
    return fa.output_target(option, path)


def _new_output(option: str, path: Optional[Path], force: bool):
    """``_output`` of an option that writes a new file: an existing one only with --force."""
    if path is not None and path.exists() and not force:
        fail(f"{option} '{path}': the file exists; expected a new path, or --force to "
             "overwrite it", key=option)
    return _output(option, path)


def _write(target, write: Callable) -> None:
    """Fill ``target`` through ``write(binary file object)``."""
    fa.write_output(target, write)


def _load(case: str, overrides: Optional[list[str]]):
    return fa.load_case(case, overrides or [])


def _analysis(case: str, overrides: Optional[list[str]]):
    loaded = _load(case, overrides)
    return loaded, fa.analyze(loaded)


VERDICT_COLOURS = {"PASS": typer.colors.GREEN, "WARN": typer.colors.YELLOW,
                   "FAIL": typer.colors.RED}


def _coloured(text: str) -> str:
    """The verdict banner in green, amber or red on a terminal (the words carry it too)."""
    if not sys.stdout.isatty():
        return text
    lines = text.split("\n")
    for i, line in enumerate(lines):
        word = line.removeprefix("verdict: ")[:4]
        if line.startswith("verdict: ") and word in VERDICT_COLOURS:
            lines[i] = typer.style(line, fg=VERDICT_COLOURS[word], bold=True)
    return "\n".join(lines)


def _print_analysis(loaded, result, as_json: bool) -> None:
    if as_json:
        typer.echo(json.dumps(result.to_json_dict()))
    else:
        typer.echo(_coloured(fa.analysis_text(result, loaded.load.force)))


def _gate(verdict: str, loaded, strict: bool) -> None:
    """Exit 1 on ``fail``, and on ``warn`` with --strict or requirements.strict = true."""
    strict = strict or bool((loaded.document.get("requirements") or {}).get("strict"))
    if verdict == "fail" or (verdict == "warn" and strict):
        raise typer.Exit(code=1)


JunitOpt = Annotated[Optional[Path], typer.Option(
    "--junit", help="Also write the checks as JUnit XML (one testcase per check) to FILE.")]


def _write_junit(target, case: str, loaded, result) -> None:
    if target is not None:
        name = loaded.name or case
        _write(target, lambda f: f.write(fa.junit_xml([(name, result)])))


@app.command()
def analyze(case: CaseArg, set_: SetOpt = None, json_: JsonOpt = False,
            junit: JunitOpt = None) -> None:
    """Analyse a design: eigenvalues, equilibrium, effective stiffness, checks, Bode data.

    Prints the verdict; `check` is the gate. Exit codes: 0 it ran (whatever the verdict),
    2 bad input."""
    target = _output("--junit", junit)
    loaded, result = _analysis(case, set_)
    _print_analysis(loaded, result, json_)
    _write_junit(target, case, loaded, result)


@app.command()
def check(case: CaseArg, set_: SetOpt = None, json_: JsonOpt = False,
          strict: StrictOpt = False, junit: JunitOpt = None) -> None:
    """Gate for CI: the verdict pass, warn or fail.

    Exit codes: 0 pass or warn (1 for warn with --strict or requirements.strict = true),
    1 fail, 2 bad input."""
    target = _output("--junit", junit)
    loaded, result = _analysis(case, set_)
    _print_analysis(loaded, result, json_)
    _write_junit(target, case, loaded, result)
    _gate(result.verdict, loaded, strict)


def _result_json(option: str, path: Path) -> dict:
    try:
        data = json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as err:
        fail(f"{option} '{path}': cannot be read as an analyze --json result ({err})",
             key=option)
    if not isinstance(data, dict) or not isinstance(data.get("checks"), list):
        fail(f"{option} '{path}': not an analyze --json result (expected an object with a "
             "'checks' list)", key=option)
    return data


@app.command()
def compare(
    base: Annotated[Path, typer.Argument(help="The baseline: an `analyze --json` result.")],
    new: Annotated[Path, typer.Argument(help="The new `analyze --json` result.")],
    tolerance: Annotated[float, typer.Option(
        "--tolerance", help="Relative worsening of a margin or requirement value that counts "
                            "as a regression (default 0.05, i.e. 5 %).")] = 0.05,
    json_: JsonOpt = False,
) -> None:
    """Compare two `analyze --json` results for regressions.

    Lists checks whose verdict changed, margins and requirements that got worse beyond the
    tolerance. Exit codes: 0 no regression, 1 a regression, 2 bad input."""
    if not 0 <= tolerance < 1e12:
        fail(f"--tolerance {tolerance:g}: expected a relative change >= 0", key="--tolerance")
    comparison = fa.compare_results(_result_json("BASE", base), _result_json("NEW", new),
                                    tolerance)
    typer.echo(json.dumps(comparison.to_json_dict()) if json_
               else fa.comparison_text(comparison, tolerance))
    if comparison.regressed:
        raise typer.Exit(code=1)


@app.command()
def bode(
    case: CaseArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="Figure file: .svg or .png.")],
    set_: SetOpt = None,
) -> None:
    """Draw the Bode plot of the achieved admittance next to the desired one.

    Exit codes: 0 written, 1 no frequency response to draw (the loop is not defined or not
    stable; no file written), 2 bad input."""
    figure_format = _figure_path("--output", output)
    target = _output("--output", output)
    loaded, result = _analysis(case, set_)
    if result.frequency_response is None:
        fail("the loop is not defined, so it has no frequency response", code=1)
    if result.frequency_response.achieved is None:
        fail(f"{result.frequency_response.achieved_reason}; no Bode plot drawn", code=1)
    figure = fa.bode_figure(result.frequency_response, title=loaded.name)
    _write(target, lambda handle: figure.savefig(handle, format=figure_format))
    typer.echo(f"wrote {output}")


SIMULATION_CSV_COLUMNS = {
    "planar": ["t", "q1", "q2", "q3", "x", "y", "phi", "x_d", "y_d", "phi_d", "fb_x", "fb_y",
               "fb_mz"],
    "one-dof": ["t", "x", "x_d", "fb"],
}
SPATIAL_WRENCH = ["fb_x", "fb_y", "fb_z", "fb_mx", "fb_my", "fb_mz"]


def csv_columns(case) -> list[str]:
    """Simulation CSV header: the planar and 1-DOF contracts, and for URDF cases the same
    pattern (joints, pose, set-point, base wrench) in the case's task coordinates."""
    if case.kind != "urdf":
        return SIMULATION_CSV_COLUMNS[case.kind]
    if case.robot.task == "planar":
        return SIMULATION_CSV_COLUMNS["planar"]
    axes = list(case.axes)
    joints = [f"q{i + 1}" for i in range(len(case.robot.q0))]
    wrench = SPATIAL_WRENCH[:3] if case.robot.task == "position" else SPATIAL_WRENCH
    return ["t", *joints, *axes, *[f"{a}_d" for a in axes], *wrench]


def _simulation_table(case, result):
    """Rows of the CSV: absolute values in SI units, columns as csv_columns(case)."""
    import numpy as np  # not at the top: main() limits the BLAS threads before NumPy loads

    if case.kind == "one-dof":
        return np.column_stack([result.t, result.pose, result.setpoint, result.base_wrench])
    joints = result.states[:, :len(case.robot.q0)]
    return np.column_stack([result.t, joints, result.pose, result.setpoint, result.base_wrench])


def _write_csv(target, case, result) -> None:
    import numpy as np  # not at the top: main() limits the BLAS threads before NumPy loads

    table = _simulation_table(case, result)
    _write(target, lambda handle: np.savetxt(handle, table, delimiter=",", fmt="%.17g",
                                             header=",".join(csv_columns(case)), comments=""))


def _figure_path(option: str, path: Path) -> str:
    suffix = path.suffix.lower()
    if suffix not in (".svg", ".png"):
        fail(f"{option} '{path}': expected a file ending in .svg or .png")
    return suffix[1:]


@app.command()
def simulate(
    case: CaseArg,
    set_: SetOpt = None,
    csv: Annotated[Optional[Path], typer.Option("--csv", help="Write the samples as CSV.")] = None,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Figure: .svg or .png.")] = None,
    json_: JsonOpt = False,
    rtol: Annotated[Optional[float], typer.Option(help="Relative tolerance.")] = None,
    atol: Annotated[Optional[float], typer.Option(help="Absolute tolerance.")] = None,
    max_seconds: Annotated[float, typer.Option(
        "--max-seconds", help="Stop the run (exit 1) after this many seconds of wall clock.")]
        = fa.MAX_SIMULATION_SECONDS,
    strict: StrictOpt = False,
) -> None:
    """Simulate the nonlinear closed loop under the case's load step, judged.

    The run is judged against the requirements that apply to a run (converged,
    response_fidelity, decay_rate). Exit codes: 0 pass or warn (1 for warn with --strict),
    1 diverged, stopped (--max-seconds) or failed a requirement, 2 bad input."""
    plot_format = _figure_path("--plot", plot) if plot else None
    for name, value in (("--rtol", rtol), ("--atol", atol)):
        if value is not None and not 0 < value < 1:
            fail(f"{name} = {value:g}: expected a number between 0 and 1")
    if not 0 < max_seconds <= 86400:
        fail(f"--max-seconds = {max_seconds:g}: expected a number of seconds above 0 and at "
             "most 86400", key="--max-seconds")
    csv_target, plot_target = _output("--csv", csv), _output("--plot", plot)
    loaded = _load(case, set_)
    progress = SimulationProgress(sys.stderr.isatty())
    result = fa.simulate(loaded, rtol=rtol, atol=atol, max_seconds=max_seconds,
                         progress=progress)
    progress.finish()
    if csv:
        _write_csv(csv_target, loaded, result)
    if plot:
        figure = fa.response_figure(result, title=loaded.name)
        _write(plot_target, lambda handle: figure.savefig(handle, format=plot_format))
    if json_:
        typer.echo(json.dumps(result.to_json_dict()))
    else:
        typer.echo(_coloured(fa.simulation_text(result)))
    if not result.success:
        typer.echo(f"error: {result.message}", err=True)
    _gate(result.verdict, loaded, strict)


class SimulationProgress:
    """The simulated time on one stderr line, once a run has taken 3 s (tty only)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled, self.start, self.shown = enabled, time.perf_counter(), False

    def __call__(self, t: float, duration: float) -> None:
        elapsed = time.perf_counter() - self.start
        if self.enabled and elapsed >= 3.0:
            self.shown = True
            sys.stderr.write(f"\r\033[Ksimulate: t = {t:.4g} s of {duration:g} s after "
                             f"{elapsed:.0f} s")
            sys.stderr.flush()

    def finish(self) -> None:
        if self.shown:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


class Progress:
    """A one-line progress bar on stderr, shown once a run has taken a second (tty only)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled and sys.stderr.isatty()
        self.start = time.perf_counter()
        self.shown = False

    def __call__(self, done: int, total: int) -> None:
        if not self.enabled or (not self.shown and time.perf_counter() - self.start < 1.0):
            return
        self.shown = True
        filled = int(30 * done / max(total, 1))
        sys.stderr.write(f"\r[{'#' * filled}{'.' * (30 - filled)}] {done}/{total} points")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()


def _json_spool(wanted: bool):
    """The temporary file (in TMPDIR, removed on close) that holds --json's rows until the
    head is known; a null context without --json."""
    if not wanted:
        return contextlib.nullcontext()
    try:
        return tempfile.TemporaryFile(prefix=".fts-sweep-rows.")
    except OSError as err:
        fail(f"--json: cannot create the temporary file that holds the rows in "
             f"'{tempfile.gettempdir()}' ({err.strerror or err}); set TMPDIR to a writable "
             "folder", key="--json")


def _design_verdict(document: dict) -> tuple:
    """fa.design_verdict, looked up where it runs: in the process beside the sweep, which
    then loads the analysis for it (a 1-DOF map's own process loads none of it)."""
    return fa.design_verdict(document)


def _stream_sweep(loaded, axes, csv_target, spool, grids: bool, options: dict):
    """Run the sweep with its rows streamed to the CSV file (temporary file, then rename) and
    to the JSON spool; returns the SweepSummary with the design's own verdict."""
    columns = fa.sweep_columns(loaded.document, axes)[0]
    done = []
    # the case's own analyze in a process of its own while workers compute the rows
    verdict = (fa.beside(_design_verdict, loaded.document)
               if (csv_target or spool) and fa.forks_workers(loaded.document, axes, **{
                   k: options[k] for k in ("executor", "jobs")}) else lambda: None)
    # a map from the closed forms alone: the analysis stays unloaded here (start-up)
    stream = (fa.stream_sweep if fa.judged_points(loaded.document, axes) else fa.stream_rows)

    def run(handle=None) -> None:
        sinks = ([fa.CsvRows(handle, columns, axes)] if handle is not None else []) + (
            [fa.JsonRows(spool, axes)] if spool is not None else [])
        done.append(stream(loaded.document, axes, sinks, grids=grids, overlap=bool(sinks),
                           **options))

    if csv_target is not None:
        _write(csv_target, run)
    else:
        run()
    return fa.with_verdict(done[0], verdict() or fa.design_verdict(loaded.document))


@app.command()
def sweep(
    case: CaseArg,
    grid: Annotated[list[str], typer.Option(
        "--grid", help="Axis section.key=start:stop:count (key\\[i] for a component). 1 or 2.")],
    log: Annotated[Optional[list[str]], typer.Option(
        "--log", help="Space this grid key logarithmically. Repeatable.")] = None,
    set_: SetOpt = None,
    csv: Annotated[Optional[Path], typer.Option("--csv", help="Write the table as CSV.")] = None,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Figure: .svg or .png.")] = None,
    json_: JsonOpt = False,
    junit: Annotated[Optional[Path], typer.Option(
        "--junit", help="Also write JUnit XML to FILE: one testcase per check, failed where "
                        "the check fails at any grid point (with the count).")] = None,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar.")] = False,
    executor: Annotated[str, typer.Option(help="local or dask.")] = "local",
    scheduler: Annotated[Optional[str], typer.Option(
        help="Dask scheduler address, with --executor dask.")] = None,
    jobs: Annotated[int, typer.Option(
        help="Local worker processes; 0: every core for planar grids, one beside the "
             "writer for large 1-DOF grids to --csv/--json.")] = 0,
    contacts: Annotated[bool, typer.Option(
        "--contacts", help="Run the body-contact scan at every point (its warning enters the "
        "verdict column).")] = False,
) -> None:
    """Feasibility map: stability, every check and the verdict over a grid.

    Per point the effective stiffness and the verdict (2 pass, 1 warn, 0 fail). Exit codes:
    0 it ran (whatever the points' verdicts), 2 bad input."""
    plot_format = _figure_path("--plot", plot) if plot else None
    if executor not in ("local", "dask"):
        fail(f"--executor '{executor}': expected local or dask")
    if jobs < 0:
        fail(f"--jobs = {jobs}: expected a whole number >= 0 (0: every core)")
    csv_target, plot_target = _output("--csv", csv), _output("--plot", plot)
    junit_target = _output("--junit", junit)
    loaded = _load(case, set_)
    axes = fa.parse_grids(grid, loaded.document, log or [], plot=plot_format,
                                table=False)
    options = {"executor": executor, "scheduler": scheduler, "progress": Progress(not quiet),
               "jobs": jobs, "contacts": contacts}
    with _json_spool(json_) as spool:
        result = _stream_sweep(loaded, axes, csv_target, spool, plot is not None, options)
        if plot:
            figure = fa.sweep_figure(result, fa.analytic_boundaries(result, loaded.document),
                                  title=loaded.name)
            _write(plot_target, lambda handle: figure.savefig(handle, format=plot_format))
        if json_:
            fa.write_json_spooled(result, spool, sys.stdout)  # json.dumps(to_json_dict())
            sys.stdout.flush()
    if junit_target is not None:
        _write(junit_target, lambda f: f.write(fa.sweep_junit_xml(result, loaded.name or case)))
    if not json_:
        typer.echo(fa.sweep_text(result))


class TuneProgress:
    """Best so far, feasible count and evaluations on stderr: one line rewritten on a
    terminal, else a line every few seconds; nothing with --quiet."""

    def __init__(self, enabled: bool, label: str) -> None:
        self.enabled, self.label = enabled, label
        self.tty = sys.stderr.isatty()
        self.last, self.shown = -math.inf, False

    def __call__(self, evaluations: int, budget: int, feasible: int, best) -> None:
        now = time.perf_counter()
        if not self.enabled or now - self.last < (0.2 if self.tty else 5.0):
            return
        self.last, self.shown = now, True
        value = ("none passes yet" if not best.feasible else
                 f"best {self.label} = {best.objective:.6g}" if best.objective is not None
                 else "best: passes")
        line = f"tune: {evaluations}/{budget} evaluations, {feasible} pass, {value}"
        sys.stderr.write(f"\r\033[K{line}" if self.tty else line + "\n")
        sys.stderr.flush()

    def finish(self) -> None:
        if self.enabled and self.tty and self.shown:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


@app.command()
def tune(
    case: CaseArg,
    free: Annotated[list[str], typer.Option(
        "--free", help="A free parameter KEY=LO:HI, KEY\\[i]=LO:HI (one entry) or KEY*=LO:HI "
                       "(one factor on a whole vector or matrix key). Repeatable.")],
    log: Annotated[Optional[list[str]], typer.Option(
        "--log", help="Search this free key on a log scale (the same spelling). "
                      "Repeatable.")] = None,
    set_: SetOpt = None,
    minimize: Annotated[Optional[str], typer.Option(
        "--minimize", help="Minimise this check's value (e.g. stiffness_error) instead of "
                           "maximising the smallest slack.")] = None,
    maximize: Annotated[Optional[str], typer.Option(
        "--maximize", help="Maximise this check's value (e.g. sample_time_margin).")] = None,
    strict: Annotated[bool, typer.Option(
        "--strict", help="A design passes only without a warning (as check --strict).")]
        = False,
    seed: Annotated[int, typer.Option(help="Seed of the search (same seed, same result).")]
        = 0,
    budget: Annotated[int, typer.Option(help="At most this many designs evaluated.")] = 600,
    output: Annotated[Optional[Path], typer.Option(
        "-o", "--output", help="Write the tuned case to FILE (never over a file without "
                               "--force).")] = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite FILE.")] = False,
    json_: JsonOpt = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress on stderr.")] = False,
    executor: Annotated[str, typer.Option(help="local or dask.")] = "local",
    scheduler: Annotated[Optional[str], typer.Option(
        help="Dask scheduler address, with --executor dask.")] = None,
    jobs: Annotated[int, typer.Option(help="Local worker processes (1: this one).")] = 1,
) -> None:
    """Search the free parameters for the design `check` passes (with --strict: without a
    warning) with the best objective. Exit codes: 0 a passing design was found, 1 none (the
    least violating one is shown), 2 bad input."""
    if executor not in ("local", "dask"):
        fail(f"--executor '{executor}': expected local or dask", key="--executor")
    target = _new_output("-o", output, force)
    loaded = _load(case, set_)
    progress = TuneProgress(not quiet, minimize or maximize or "smallest slack")
    result = fa.tune(loaded, free, log or [], minimize=minimize, maximize=maximize,
                     strict=strict, seed=seed, budget=budget, executor=executor, jobs=jobs,
                     scheduler=scheduler, progress=progress)
    progress.finish()
    if target is not None:
        folder = Path(output).resolve().parent
        _write(target, lambda f: f.write(result.case_toml(folder).encode("utf-8")))
    typer.echo(json.dumps(result.to_json_dict()) if json_ else fa.tune_text(result))
    if target is not None and not json_:
        typer.echo(f"wrote {output}")
    if not result.found:
        raise typer.Exit(code=1)


class _ReportProgress:
    """Which report section is being computed, on one stderr line (only when it is a tty)."""

    def __init__(self, enabled: bool) -> None:
        self.enabled = enabled

    def __call__(self, done: int, total: int, title: str) -> None:
        if self.enabled:
            where = f"{done}/{total} ready" if total and done else "computing"
            sys.stderr.write(f"\r\033[Kreport: {where}: {title}")
            sys.stderr.flush()

    def finish(self) -> None:
        if self.enabled:
            sys.stderr.write("\r\033[K")
            sys.stderr.flush()


REPORT_ONLY_PRESETS = {"paper": "the paper reproduction: Section III and Figs. 6-8 (report only)"}


@app.command()
def report(
    case: CaseArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="HTML file to write.")],
    set_: SetOpt = None,
    strict: StrictOpt = False,
) -> None:
    """Write a self-contained HTML stability report (`paper` reproduces the paper).

    Exit codes: 0 written, every design pass or warn (1 for warn with --strict); 1 written,
    a design fails; 2 bad input (no file written)."""
    if output.suffix.lower() not in (".html", ".htm"):
        fail(f"--output '{output}': expected a file ending in .html")
    target = _output("--output", output)
    command = ["fts-analyze", "report", case, "-o", str(output)]
    for override in set_ or []:
        command += ["--set", override]
    progress = _ReportProgress(sys.stderr.isatty())
    claims = None
    if case == "paper":
        if set_:
            fail("--set: the paper report takes no overrides (it is the paper's own designs)")
        title = "fts-analyze: reproduction of Ott & Nakamura"
        sections, overlays = fa.compute_paper(
            progress=progress, meanwhile=lambda: fa.prepare_rendering(__version__))
        claims = fa.paper_claims(sections, overlays)
    else:
        loaded = _load(case, set_)
        fa.simulation_samples(loaded)  # the report simulates: refuse a run too long, first
        title = f"fts-analyze report: {loaded.name or case}"
        # its analysis, run and contact map side by side (report_parts.workers_for)
        spec = fa.SectionSpec(loaded, source=case, overrides=tuple(set_ or ()))
        sections = fa.compute_sections([spec], progress=progress,
                                       meanwhile=lambda: fa.prepare_rendering(__version__))[0]
    progress.finish()
    html = fa.render_report(
        title, sections, shlex.join(command), __version__,
        datetime.now(timezone.utc).strftime("%Y-%m-%dT%H:%M:%SZ"), claims)
    _write(target, lambda handle: handle.write(html.encode("utf-8")))
    verdicts = {s.verdict for s in sections}
    verdict = "fail" if "fail" in verdicts else ("warn" if "warn" in verdicts else "pass")
    typer.echo(f"wrote {output} ({verdict.upper()})")
    # the file is written either way: CI keeps it as an artifact
    if case != "paper":
        strict = strict or bool((loaded.document.get("requirements") or {}).get("strict"))
    if verdict == "fail" or (verdict == "warn" and strict):
        raise typer.Exit(code=1)


@app.command()
def contacts(
    case: CaseArg,
    set_: SetOpt = None,
    points: Annotated[int, typer.Option("--points", help="Points per link or segment.")]
        = fa.POINTS_PER_LINK,
    json_: JsonOpt = False,
    plot: Annotated[Optional[Path], typer.Option("--plot", help="Map: .svg or .png.")] = None,
    csv: Annotated[Optional[Path], typer.Option("--csv", help="Write the points as CSV.")] = None,
    fail_under: Annotated[Optional[float], typer.Option(
        "--fail-under", help="Exit 1 when some point's environment margin is below this "
        "stiffness [N/m] (then not-passive points that withstand it pass).")] = None,
) -> None:
    """Map the arm's body: port passivity, stiffness and environment margin along it.

    Points along every link (or joint segment) and the tip. Exit codes: 0 every point
    passive, 1 a point not passive (with --fail-under K: a margin below K) or the loop not
    stable, 2 bad input."""
    plot_format = _figure_path("--plot", plot) if plot else None
    if not 1 <= points <= 50:
        fail(f"--points = {points}: expected a whole number from 1 to 50")
    if fail_under is not None and not 0 <= fail_under <= 1e12:
        fail(f"--fail-under = {fail_under:g}: expected a stiffness from 0 to 1e12 N/m")
    plot_target, csv_target = _output("--plot", plot), _output("--csv", csv)
    loaded = _load(case, set_)
    result = fa.contact_map(loaded, points)
    if plot and result.not_stable is None:
        figure = fa.contact_map_figure(result, title=loaded.name)
        _write(plot_target, lambda handle: figure.savefig(handle, format=plot_format))
    if csv:
        def write(tmp: Path) -> None:
            with open(tmp, "w", newline="") as handle:
                writer = csv_module.writer(handle)
                writer.writerow(fa.CONTACT_CSV_COLUMNS)
                writer.writerows(fa.contact_csv_rows(result))

        fa.write_output(csv_target, write, by_path=True)
    if json_:
        typer.echo(json.dumps(result.to_json_dict()))
    else:
        typer.echo(fa.contact_text(result))
    if result.not_stable is not None:
        typer.echo(f"error: {result.not_stable}: no contact map (and no --plot) drawn", err=True)
        raise typer.Exit(code=1)
    if fail_under is not None:
        if result.below(fail_under):
            raise typer.Exit(code=1)
    elif any(p.verdict == "not-passive" for p in result.points):
        raise typer.Exit(code=1)


def _xacro_args(pairs: Optional[list[str]]) -> dict:
    args = {}
    for pair in pairs or []:
        name, sep, value = pair.partition("=")
        if not sep or not name.strip():
            fail(f"--xacro-arg '{pair}': expected NAME=VALUE", key="--xacro-arg")
        args[name.strip()] = value
    return args


XacroArgOpt = Annotated[Optional[list[str]], typer.Option(
    "--xacro-arg", help="A xacro argument NAME=VALUE for a .xacro file. Repeatable.")]


@app.command()
def inspect(urdf: Annotated[str, typer.Argument(help="URDF or xacro file, or package:// URI.")],
            xacro_arg: XacroArgOpt = None, json_: JsonOpt = False) -> None:
    """Show what a URDF holds: joints, links, frames, end-effector and sensor candidates.

    Also the total mass and the base wrench at rest at the zero pose. Exit codes: 0 shown,
    2 bad input."""
    info = fa.inspect_urdf(urdf, _xacro_args(xacro_arg))
    typer.echo(json.dumps(info) if json_ else fa.inspection_text(info))


def _q0_values(text: str) -> list[float]:
    parts = [p for p in text.strip().strip("[]").replace(",", " ").split() if p]
    try:
        values = [float(p) for p in parts]
    except ValueError:
        fail(f"--q0 '{text}': expected numbers [rad, m], e.g. \"[0.0, -1.2, 1.5]\"", key="--q0")
    if not values:
        fail(f"--q0 '{text}': expected one number per joint of the chain", key="--q0")
    return values


@app.command()
def init(
    urdf: Annotated[str, typer.Argument(help="URDF or xacro file, or package:// URI.")],
    out: Annotated[Optional[Path], typer.Option(
        "-o", "--output", help="Write the case to FILE (never over a file without --force); "
                               "default: print it.")] = None,
    task: Annotated[str, typer.Option(help="spatial, planar or position.")] = "spatial",
    end_effector: Annotated[Optional[str], typer.Option(
        "--end-effector", help="The end-effector frame (default: the tip of the longest "
                               "chain, tool0-like where there is one).")] = None,
    sensor_frame: Annotated[Optional[str], typer.Option(
        "--sensor-frame", help="F_b's frame (default: the base link).")] = None,
    q0: Annotated[Optional[str], typer.Option(
        "--q0", help="The rest pose, one value per chain joint (default: searched).")] = None,
    sample_time: Annotated[Optional[float], typer.Option(
        "--sample-time", help="Controller period [s]: adds [implementation].")] = None,
    xacro_arg: XacroArgOpt = None,
    force: Annotated[bool, typer.Option("--force", help="Overwrite FILE.")] = False,
) -> None:
    """Write a starting case for a URDF arm that analyses.

    A regular q0, joint PD gains from the arm's inertia, a target impedance that passes
    inertia_condition, \\[sources] for every value. Says which end effector it picked and
    which joints it locked (on stderr). Exit codes: 0 written, 2 bad input."""
    if sample_time is not None and not 0 < sample_time <= 1:
        fail(f"--sample-time = {sample_time:g}: expected a period in seconds, > 0 and <= 1",
             key="--sample-time")
    target = _new_output("-o", out, force)
    values = _q0_values(q0) if q0 is not None else None
    case = fa.starting_case(urdf, task, end_effector, sensor_frame, values, sample_time,
                            _xacro_args(xacro_arg))
    for note in case.notes:
        typer.echo(f"init: {note}", err=True)
    if target is None:
        typer.echo(case.toml(Path.cwd()), nl=False)
        return
    folder = Path(out).resolve().parent
    _write(target, lambda f: f.write(case.toml(folder).encode("utf-8")))
    typer.echo(f"init: wrote {out}", err=True)


@app.command()
def presets() -> None:
    """List the built-in presets."""
    for name in fa.preset_names():
        typer.echo(f"{name}\t{fa.preset_description(name)}")
    for name, description in REPORT_ONLY_PRESETS.items():
        typer.echo(f"{name}\t{description}")


@app.command()
def show(case: CaseArg, set_: SetOpt = None) -> None:
    """Print the resolved case (preset or file, overrides and defaults applied) as TOML."""
    loaded = _load(case, set_)
    typer.echo(fa.case_toml(loaded.document), nl=False)
    if "d" in loaded.document["position_controller"]:
        return
    if loaded.kind == "one-dof":
        typer.echo(f"# derived: position_controller.d = {loaded.controller.d:.6g} N s/m "
                   "(from damping_ratio)")
    else:
        typer.echo("# derived: position_controller.d by double diagonalization against M(q), "
                   "configuration dependent")


@app.command()
def version() -> None:
    """Print the tool version."""
    typer.echo(__version__)


def main() -> None:
    """Console-script entry point: one BLAS thread unless the user set a thread count."""
    fa.limit_environment()  # before anything imports NumPy (fts_analysis/numerics/threads.py)
    app(prog_name="fts-analyze")


if __name__ == "__main__":
    main()
