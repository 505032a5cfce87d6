"""fts-analyze: checks for admittance control with a base force/torque sensor.

The method is Ott & Nakamura, "Base Force/Torque Sensing for Position based Cartesian
Impedance Control". Data flows one way: case -> model -> closed loop -> results -> figures,
text and reports (docs/architecture.md).

This is the public API, what the command line uses and scripts should use::

    from fts_analysis import load_case, analyze, simulate
    case = load_case("paper-L", ["implementation.sample_time=0.001"])
    result = analyze(case)          # AnalysisResult: .passed, .eigenvalues, .checks, ...
    run = simulate(case)            # SimulationResult: .t, .pose, .success, ...

Each name is defined in its layer (the table below says where) and imported on first use, so
``import fts_analysis`` loads neither NumPy nor the analysis: the command line limits the BLAS
threads before NumPy loads, and ``fts-analyze --help`` starts fast.
"""

from __future__ import annotations

import importlib

from fts_analysis.errors import (
    CaseError,
    ConfigurationError,
    FtsError,
    OutputError,
    ResourceError,
    error_key,
    finite_numerics,
)

__version__ = "0.1.0"

# public name -> (module that defines it, its name there)
_EXPORTS = {
    # case files and presets (case/)
    "load_case": ("fts_analysis.case.document", "load_case"),
    "build_case": ("fts_analysis.case.document", "build_case"),
    "read_document": ("fts_analysis.case.document", "read_document"),
    "preset_names": ("fts_analysis.case.document", "preset_names"),
    "preset_description": ("fts_analysis.case.document", "preset_description"),
    "simulation_samples": ("fts_analysis.case.document", "simulation_samples"),
    "MAX_SIMULATION_SECONDS": ("fts_analysis.case.limits", "MAX_SIMULATION_SECONDS"),
    "POINTS_PER_LINK": ("fts_analysis.case.limits", "POINTS_PER_LINK"),
    "case_toml": ("fts_analysis.case.toml_text", "case_toml"),
    # the closed loop and the controller as it runs (loops/)
    "closed_loop": ("fts_analysis.loops.build", "closed_loop"),
    "CartesianLoop": ("fts_analysis.loops.cartesian", "CartesianLoop"),
    "AdmittanceController": ("fts_analysis.loops.controller", "AdmittanceController"),
    # analysis and simulation
    "analyze": ("fts_analysis.analysis.run", "analyze"),
    "contact_map": ("fts_analysis.analysis.run", "contact_map"),
    "AnalysisResult": ("fts_analysis.analysis.result", "AnalysisResult"),
    "Check": ("fts_analysis.analysis.checks", "Check"),
    "ContactMap": ("fts_analysis.analysis.contacts", "ContactMap"),
    "contact_text": ("fts_analysis.analysis.contacts", "contact_text"),
    "contact_csv_rows": ("fts_analysis.analysis.contacts", "csv_rows"),
    "CONTACT_CSV_COLUMNS": ("fts_analysis.analysis.contacts", "CSV_COLUMNS"),
    "simulate": ("fts_analysis.simulation.run", "simulate"),
    "SimulationResult": ("fts_analysis.simulation.continuous", "SimulationResult"),
    # sweeps (feasibility maps)
    "run_sweep": ("fts_analysis.sweep.evaluate", "run_sweep"),
    "parse_grids": ("fts_analysis.sweep.grid", "parse_grids"),
    "stream_sweep": ("fts_analysis.sweep.evaluate", "stream_sweep"),
    "stream_rows": ("fts_analysis.sweep.stream", "stream_rows"),
    "judged_points": ("fts_analysis.sweep.columns", "judged_points"),
    "design_verdict": ("fts_analysis.sweep.evaluate", "design_verdict"),
    "with_design_verdict": ("fts_analysis.sweep.evaluate", "with_design_verdict"),
    "with_verdict": ("fts_analysis.sweep.summary", "with_verdict"),
    "analytic_boundaries": ("fts_analysis.sweep.evaluate", "analytic_boundaries"),
    "SweepResult": ("fts_analysis.sweep.evaluate", "SweepResult"),
    "sweep_columns": ("fts_analysis.sweep.columns", "sweep_columns"),
    "CsvRows": ("fts_analysis.sweep.output", "CsvRows"),
    "JsonRows": ("fts_analysis.sweep.output", "JsonRows"),
    "write_json_spooled": ("fts_analysis.sweep.output", "write_json_spooled"),
    "beside": ("fts_analysis.sweep.stream", "beside"),
    "forks_workers": ("fts_analysis.sweep.stream", "forks_workers"),
    # tune: the design that passes, with the best margin (tuning/)
    "tune": ("fts_analysis.tuning.search", "tune"),
    "TuneResult": ("fts_analysis.tuning.result", "TuneResult"),
    # figures and text
    "bode_figure": ("fts_analysis.plotting.bode", "bode_figure"),
    "response_figure": ("fts_analysis.plotting.response", "response_figure"),
    "sweep_figure": ("fts_analysis.plotting.sweep", "sweep_figure"),
    "contact_map_figure": ("fts_analysis.plotting.contacts", "contact_map_figure"),
    "pole_map_figure": ("fts_analysis.plotting.poles", "pole_map_figure"),
    "analysis_text": ("fts_analysis.text.summaries", "analysis_text"),
    "simulation_text": ("fts_analysis.text.summaries", "simulation_text"),
    "sweep_text": ("fts_analysis.text.sweep", "sweep_text"),
    "tune_text": ("fts_analysis.text.tune", "tune_text"),
    # reports
    "case_section": ("fts_analysis.report.sections", "case_section"),
    "paper_sections": ("fts_analysis.report.sections", "paper_sections"),
    "render_report": ("fts_analysis.report.sections", "render_report"),
    "prepare_rendering": ("fts_analysis.report.sections", "prepare_rendering"),
    "compute_paper": ("fts_analysis.report.paper", "compute_paper"),
    "paper_claims": ("fts_analysis.report.paper", "paper_claims"),
    "SectionSpec": ("fts_analysis.report.parts", "SectionSpec"),
    "compute_sections": ("fts_analysis.report.parts", "compute_sections"),
    # robots from their makers' files (models/)
    "inspect_urdf": ("fts_analysis.models.urdf_inspect", "inspect_urdf"),
    "inspection_text": ("fts_analysis.models.urdf_inspect", "inspection_text"),
    "starting_case": ("fts_analysis.analysis.starting_case", "starting_case"),
    # CI: JUnit XML and comparisons of results (text/)
    "junit_xml": ("fts_analysis.text.junit", "junit_xml"),
    "sweep_junit_xml": ("fts_analysis.text.junit", "sweep_junit_xml"),
    "compare_results": ("fts_analysis.text.compare", "compare_results"),
    "comparison_text": ("fts_analysis.text.compare", "comparison_text"),
    "DEFAULT_TOLERANCE": ("fts_analysis.text.compare", "DEFAULT_TOLERANCE"),
    # output files and threads
    "output_target": ("fts_analysis.output", "output_target"),
    "write_output": ("fts_analysis.output", "write_output"),
    "limit_environment": ("fts_analysis.numerics.threads", "limit_environment"),
    "single_threaded": ("fts_analysis.numerics.threads", "single_threaded"),
}

__all__ = sorted([*_EXPORTS, "CaseError", "ConfigurationError", "FtsError", "OutputError",
                  "ResourceError", "error_key", "finite_numerics", "__version__"])


def __getattr__(name: str):
    """A public name's object, imported from its module on first use (PEP 562)."""
    if name not in _EXPORTS:
        raise AttributeError(f"module 'fts_analysis' has no attribute '{name}'")
    module, attribute = _EXPORTS[name]
    value = getattr(importlib.import_module(module), attribute)
    globals()[name] = value  # later lookups skip this function
    return value


def __dir__() -> list[str]:
    return __all__
