"""A report section computed in three independent parts, so that processes can share them.

- ``analysis``: the linear analysis with its pole map, Bode plot and sampled-loop panel;
- ``run``: the nonlinear step response with its figure;
- ``contacts``: the map of the arm's body (planar and URDF cases).

None of them needs another's result, so a pool computes them side by side (the run is
started before the analysis says whether it is wanted; it is kept only where the serial
order would have run it, and re-run here where it failed, so that its error is raised as
before). ``assemble`` joins the parts into the ReportSection that ``case_section`` returns;
the serial and the pooled routes give the same section.
"""

from __future__ import annotations

import concurrent.futures
import gc
import os
from dataclasses import dataclass, replace
from typing import Callable

import numpy as np

from fts_analysis.analysis.run import analyze
from fts_analysis.case.document import value_origins
from fts_analysis.case.sections import Case
from fts_analysis.case.toml_text import case_folder, case_toml, relative_paths
from fts_analysis.report.captions import section_captions
from fts_analysis.report.panels import (
    ReportSection,
    contacts_panel,
    desired_poles,
    eigenvalue_rows,
    equilibrium_rows,
    implementation_panel,
    measurements,
    model_error_panel,
    parameter_rows,
    report_figure,
    rest_wrench,
    robustness_panel,
    sampled_panel,
    section_figures,
    sensor_panel,
    simulation_panel,
    sweep_panel,
)
from fts_analysis.report.provenance import sha256_file, sha256_text
from fts_analysis.report.summary import summary_row
from fts_analysis.simulation.run import simulate

PART_NAMES = ("analysis", "run", "contacts")


@dataclass(frozen=True)
class SectionSpec:
    """One section to compute: the case, its title and anchor, and where it came from."""

    case: Case
    title: str | None = None
    anchor: str = "section-1"
    source: str | None = None
    overrides: tuple = ()  # the section.key=value texts applied to the source
    origin: str = "--set"  # what set them (the paper report names its own section)


@dataclass(frozen=True)
class AnalysisPart:
    analysis: object  # AnalysisResult
    figures: dict  # pole map and Bode plot (inline SVG)
    sampled: dict | None  # report.sampled_panel


@dataclass(frozen=True)
class RunPart:
    run: object  # SimulationResult, None where the run raised (``failed``)
    figure: str | None  # the step response (inline SVG)
    failed: bool = False


def analysis_part(case: Case) -> AnalysisPart:
    analysis = analyze(case)
    return AnalysisPart(analysis, section_figures(case, analysis),
                        sampled_panel(case, analysis, case.axes))


def wants_run(analysis) -> bool:
    """Whether the section shows a nonlinear run (it does wherever the loop is built)."""
    return analysis.frequency_response is not None


def run_part(case: Case, speculative: bool = False) -> RunPart:
    """The run and its figure; ``speculative``: a failure is returned, not raised."""
    try:
        run = simulate(case)
    except Exception:  # noqa: BLE001  (raised again by the serial route where it matters)
        if not speculative:
            raise
        return RunPart(None, None, failed=True)
    how = ("continuous controller" if case.implementation is None
           else f"sampled at T = {case.implementation.sample_time:g} s")
    return RunPart(run, report_figure("response", run, rest=rest_wrench(case, run),
                                      title=f"step response (nonlinear simulation, {how})"))


def contacts_part(case: Case) -> dict | None:
    return contacts_panel(case)


def compute_part(spec: SectionSpec, part: str):
    """One part of one section (the pool's task)."""
    if part == "analysis":
        return analysis_part(spec.case)
    if part == "run":
        return run_part(spec.case, speculative=True)
    return contacts_part(spec.case)


def parts_of(spec: SectionSpec) -> tuple[str, ...]:
    """The parts a section has (a 1-DOF case has no contact map)."""
    return PART_NAMES if spec.case.kind != "one-dof" else PART_NAMES[:2]


def assemble(spec: SectionSpec, parts: dict):
    """The ReportSection of ``spec`` from its parts (``parts`` maps a part name to its value;
    a run that is wanted but missing or failed is computed here)."""
    case = spec.case
    found = parts["analysis"]
    analysis, axes = found.analysis, case.axes
    failures = [{"name": c.name, "detail": c.detail} for c in analysis.checks if not c.passed]
    figures, simulation, run = dict(found.figures), None, None
    if wants_run(analysis):
        ran = parts.get("run")
        if ran is None or ran.failed:
            ran = run_part(case)
        run = ran.run
        figures["step"] = ran.figure
        simulation = simulation_panel(run, axes)
        if not run.success:
            failures.append({"name": "simulation", "detail": run.message})
    sweeps = [sweep_panel(case, i, s) for i, s in enumerate(case.document.get("sweeps", []))]
    extra = analysis.extra or {}
    shown = relative_paths(case.document, case_folder(spec.source or case.name))
    section = ReportSection(
        title=spec.title or case.name or case.kind, case_name=case.name, kind=case.kind,
        variant=case.variant, passed=not failures, failures=failures,
        parameters=parameter_rows(case, shown, origins_of(spec)),
        eigenvalues=eigenvalue_rows(analysis.eigenvalues),
        checks=[{"name": c.name, "passed": c.passed, "detail": c.detail} for c in analysis.checks],
        equilibrium=equilibrium_rows(case, analysis, axes), simulation=simulation,
        figures=figures, sweeps=sweeps, implementation=implementation_panel(extra.get("sampled")),
        model_error=model_error_panel(extra.get("model_error"), case, axes),
        robustness=robustness_panel(extra),
        sensor=sensor_panel(extra.get("sensor")),
        contacts=parts["contacts"] if "contacts" in parts else contacts_panel(case),
        anchor=spec.anchor, measured=measurements(case, analysis, run),
        case_toml=case_toml(shown), run=run, not_meaningful=analysis.not_meaningful,
        sampled=found.sampled,
        warnings=[{"name": w.name, "detail": w.detail} for w in analysis.warnings],
        verdict="fail" if failures else ("warn" if analysis.warnings else "pass"))
    decay = -float(np.max(desired_poles(case.impedance).real))
    return replace(section, summary=summary_row(section, analysis, decay),
                   captions=section_captions(section), digests=case_digests(spec, section))


def case_digests(spec: SectionSpec, section) -> list[dict]:
    """SHA-256 of the resolved case as the report shows it and of the case file it came from
    (a preset ships inside the package, whose version the provenance names)."""
    digests = [{"what": "resolved case (the TOML below)", "sha256": sha256_text(section.case_toml)}]
    found = sha256_file(spec.source) if spec.source else None
    if found is not None:
        digests.append({"what": f"case file {spec.source}", "sha256": found})
    return digests


def origins_of(spec: SectionSpec) -> dict | None:
    """Where each value of the section's case came from (None when its source is unknown)."""
    if spec.source is None:
        return None
    return value_origins(spec.source, spec.overrides, spec.origin)


def serial_section(spec: SectionSpec):
    """The section computed here, part after part (the run only where it is wanted)."""
    found = {"analysis": analysis_part(spec.case)}
    if wants_run(found["analysis"].analysis):
        found["run"] = run_part(spec.case)
    if "contacts" in parts_of(spec):
        found["contacts"] = contacts_part(spec.case)
    return assemble(spec, found)


PROCESSES_PER_CORE = 2  # see workers_for


def workers_for(jobs: int, tasks: int) -> int:
    """Processes for ``tasks`` parts: ``jobs`` (0: two per core), at most one per part.

    Two per core: on a machine that other busy processes share, the scheduler gives every
    runnable process an equal share, so two busy loops beside two workers leave the report one
    of two cores and beside four workers 1.33; on an idle machine the extra workers cost their
    own start (about 0.1 s of CPU each), measured within the noise of the whole report.
    """
    return max(1, min(tasks, jobs or PROCESSES_PER_CORE * (os.cpu_count() or 1)))


def preload(kinds: set) -> None:
    """Import, before the pool forks, what the parts of cases of ``kinds`` need: the workers
    then share it instead of each paying the imports (about 0.7 s of CPU each). The
    package's own modules are imported already, at the top of this module."""
    import matplotlib.backends.backend_svg  # noqa: F401
    import matplotlib.figure  # noqa: F401
    import scipy.integrate  # noqa: F401
    if "urdf" in kinds:
        import pinocchio  # noqa: F401  (0.3 s)


def compute_sections(specs: list[SectionSpec], jobs: int = 0, order: list | None = None,
                     progress: Callable | None = None, followups: tuple = (),
                     meanwhile: Callable | None = None):
    """Every section of ``specs``, its parts spread over ``jobs`` processes (0: two per core;
    1: here, serially). ``order``: the (section index, part) tasks, longest first (default:
    section by section). ``followups``: (members, function, key); ``function(runs)``, with
    ``runs`` mapping each member index to its SimulationResult, runs in the pool as soon as
    those runs exist. ``progress(done, total, title)`` is called as each section is ready;
    ``meanwhile()`` once, here, while the pool computes (or first, without a pool).

    Returns
    -------
    (list of ReportSection in ``specs`` order, dict key -> followup result)
    """
    # default order: the contact maps (usually the longest part), then the runs, the analyses
    tasks = order or [(i, p) for p in ("contacts", "run", "analysis")
                      for i, s in enumerate(specs) if p in parts_of(s)]
    workers = workers_for(jobs, len(tasks))
    total = len(specs)
    if progress:
        progress(0, total, f"{total} section(s) in {workers} process(es)")
    if workers <= 1:
        if meanwhile:
            meanwhile()
        sections = []
        for i, spec in enumerate(specs):
            sections.append(serial_section(spec))
            if progress:
                progress(i + 1, total, spec.title or spec.case.name)
        runs = {i: s.run for i, s in enumerate(sections)}
        return sections, {key: fn({i: runs[i] for i in members})
                          for members, fn, key in followups
                          if all(runs[i] is not None for i in members)}
    return _in_pool(specs, tasks, workers, progress, followups, meanwhile)


def _in_pool(specs, tasks, workers, progress, followups, meanwhile):
    """The parts in a pool of ``workers`` forked processes that share this one's imports."""
    preload({s.case.kind for s in specs})
    # Keep the collector of the forked workers off the objects they inherit: a collection
    # touches every tracked object and so copies its memory page (copy-on-write). Measured,
    # each part in a fresh worker: 4.85-4.88 s CPU for the paper's 15 tasks, 4.03-4.58 frozen.
    gc.freeze()
    try:
        return _pool_loop(specs, tasks, workers, progress, followups, meanwhile)
    finally:
        gc.unfreeze()


def _pool_loop(specs, tasks, workers, progress, followups, meanwhile):
    """At most ``workers`` + 1 tasks handed over at a time, so that a follow-up whose runs are
    in goes before the parts still waiting (the pool takes its tasks first come, first served)."""
    waiting = [(compute_part, (specs[i], part), (i, part)) for i, part in tasks]
    found = {i: {} for i in range(len(specs))}
    sections, results, started, pending = {}, {}, set(), {}
    with concurrent.futures.ProcessPoolExecutor(workers) as pool:
        while waiting or pending:
            while waiting and len(pending) <= workers:
                function, args, what = waiting.pop(0)
                pending[pool.submit(function, *args)] = what
            if meanwhile:
                meanwhile()
                meanwhile = None
            ready, _ = concurrent.futures.wait(pending, return_when="FIRST_COMPLETED")
            for future in ready:
                what = pending.pop(future)
                if what[0] == "followup":
                    results[what[1]] = future.result()
                    continue
                i, part = what
                found[i][part] = future.result()
                if set(found[i]) == set(parts_of(specs[i])):
                    sections[i] = assemble(specs[i], found[i])
                    if progress:
                        progress(len(sections), len(specs),
                                 specs[i].title or specs[i].case.name)
            for members, fn, key in followups:
                runs = {i: _shown_run(found[i]) for i in members}
                if key not in started and all(r is not None for r in runs.values()):
                    started.add(key)
                    if all(r is not False for r in runs.values()):
                        waiting.insert(0, (fn, (runs,), ("followup", key)))
    return [sections[i] for i in range(len(specs))], results


def _shown_run(found: dict):
    """The run a section will show (False: none), None while its parts are not in yet."""
    if "analysis" not in found or "run" not in found:
        return None
    if not wants_run(found["analysis"].analysis) or found["run"].failed:
        return False
    return found["run"].run
