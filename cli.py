"""The ``fts-analyze`` command line: thin commands that parse options, call the library, print or write.

Exit codes: 0 ran and (for checks) everything passed; 1 a check failed or a simulation
diverged; 2 bad input. Library errors (FtsError) become one-line messages, never tracebacks.
"""

from __future__ import annotations

import json
import os
import sys
import tempfile
from functools import wraps
from pathlib import Path
from typing import Annotated, Callable, Optional

import typer

from fts_analysis import FtsError, __version__

app = typer.Typer(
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


def fail(message: str, code: int = 2) -> None:
    typer.echo(f"error: {message}", err=True)
    raise typer.Exit(code=code)


def guarded(command: Callable) -> Callable:
    """Turn the library's errors into a one-line message and exit code 2."""

    @wraps(command)
    def wrapper(*args, **kwargs):
        try:
            return command(*args, **kwargs)
        except FtsError as err:
            fail(str(err))

    return wrapper


def write_atomic(path: Path, write: Callable[[Path], None]) -> None:
    """Let ``write`` fill a temporary file beside ``path``, then rename it into place."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    try:
        write(Path(tmp))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _load(case: str, overrides: Optional[list[str]]):
    from fts_analysis.case import load_case

    return load_case(case, overrides or [])


def _analysis(case: str, overrides: Optional[list[str]]):
    from fts_analysis.api import analyze as run_analysis

    loaded = _load(case, overrides)
    return loaded, run_analysis(loaded)


def _print_analysis(loaded, result, as_json: bool) -> None:
    if as_json:
        typer.echo(json.dumps(result.to_json_dict()))
    else:
        from fts_analysis.text import analysis_text

        typer.echo(analysis_text(result, loaded.load.force))


@app.command()
@guarded
def analyze(case: CaseArg, set_: SetOpt = None, json_: JsonOpt = False) -> None:
    """Analyse a design: eigenvalues, equilibrium, effective stiffness, checks, Bode data."""
    loaded, result = _analysis(case, set_)
    _print_analysis(loaded, result, json_)


@app.command()
@guarded
def check(case: CaseArg, set_: SetOpt = None, json_: JsonOpt = False) -> None:
    """Gate for CI: exit 0 when the loop is stable and every check passes, 1 otherwise."""
    loaded, result = _analysis(case, set_)
    _print_analysis(loaded, result, json_)
    if not result.passed:
        raise typer.Exit(code=1)


@app.command()
@guarded
def bode(
    case: CaseArg,
    output: Annotated[Path, typer.Option("-o", "--output", help="Figure file: .svg or .png.")],
    set_: SetOpt = None,
) -> None:
    """Draw the Bode plot of the achieved admittance next to the desired one."""
    suffix = output.suffix.lower()
    if suffix not in (".svg", ".png"):
        fail(f"--output '{output}': expected a file ending in .svg or .png")
    loaded, result = _analysis(case, set_)
    if result.frequency_response is None:
        fail("the loop is not defined, so it has no frequency response", code=1)
    from fts_analysis.plotting.bode import bode_figure

    figure = bode_figure(result.frequency_response, title=loaded.name)
    write_atomic(output, lambda tmp: figure.savefig(tmp, format=suffix[1:]))
    typer.echo(f"wrote {output}")


@app.command()
def presets() -> None:
    """List the built-in presets."""
    from fts_analysis.case import preset_description, preset_names

    for name in preset_names():
        typer.echo(f"{name}\t{preset_description(name)}")


@app.command()
@guarded
def show(case: CaseArg, set_: SetOpt = None) -> None:
    """Print the resolved case (preset or file, overrides and defaults applied) as TOML."""
    import tomli_w

    loaded = _load(case, set_)
    typer.echo(tomli_w.dumps(loaded.document), nl=False)
    if "d" not in loaded.document["position_controller"]:
        typer.echo(f"# derived: position_controller.d = {loaded.controller.d!r} (from damping_ratio)")


@app.command()
def version() -> None:
    """Print the tool version."""
    typer.echo(__version__)


def main() -> None:
    """Console-script entry point."""
    app(prog_name="fts-analyze")


if __name__ == "__main__":
    main()
