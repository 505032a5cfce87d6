"""Resource bounds, checked before any work: every run ends in bounded memory and time.

Each limit is stated in the README ("Limits") and in the message that enforces it, with an
estimate of what the input would have needed.
"""

from __future__ import annotations

from fts_analysis.errors import ResourceError

MAX_SAMPLES = 1_000_000  # simulated samples: 1000 s at the 1 ms output period
MAX_SWEEP_POINTS = 50_000_000  # grid points of one sweep
MAX_DELAY = 200  # implementation.delay [samples]: the delay line is m * delay states
MAX_PD_STEPS = 1_000  # PD updates per admittance period (sample_time / pd_sample_time)
MAX_SAMPLE_TIME = 1.0  # [s] implementation.sample_time (the margin search's upper limit too)
MAX_SIMULATION_SECONDS = 50.0  # [s] default wall clock of one run (simulate --max-seconds);
# then it stops, reported (a 1e12 N/m wall needs far more: its contact mode is ~1e6 rad/s)
POINTS_PER_LINK = 5  # contact-map points per link or segment: `contacts` and the report alike
MEMORY_LIMIT = 2e9  # [bytes] estimated peak of one sweep's or simulation's results


def human_bytes(size: float) -> str:
    """``size`` in B, kB, MB, GB or TB (powers of 1000), two significant digits."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if size >= scale:
            return f"{size / scale:.3g} {unit}"
    return f"{size:.0f} B"


def count(value: float) -> str:
    """A large count the way a person writes it: 1e6, 5e7, 3.2e12; small ones in full."""
    if value < 1e5:
        return f"{value:.0f}"
    mantissa, exponent = f"{value:.2g}".split("e") if "e" in f"{value:.2g}" else (
        f"{value:.2g}", "0")
    return f"{mantissa}e{int(exponent)}"


def simulation_bytes_per_sample(joints: int, task: int) -> int:
    """Bytes a simulation keeps per sample: t, the state (2n + 2m), pose, set-point, base
    wrench and desired pose (m each), and Python's row objects (700 B). Measured peak
    resident memory per sample: 620 B (1-DOF, 1e5 samples), 800 B (paper-L, 3e4), 1000 B
    (paper-L sampled at 1 ms, 3e4); this gives 772, 900 and 900 B."""
    return 8 * (1 + 2 * joints + 6 * task) + 700


def check_samples(duration: float, period: float, joints: int, task: int) -> int:
    """The number of samples of a simulation; ResourceError past MAX_SAMPLES or MEMORY_LIMIT."""
    samples = duration / period + 1
    need = samples * simulation_bytes_per_sample(joints, task)
    if samples > MAX_SAMPLES or need > MEMORY_LIMIT:
        raise ResourceError(
            f"case key 'load.duration' = {duration:g} s gives {count(samples)} samples (one every "
            f"{period:g} s), which would need about {human_bytes(need)}; the limit is "
            f"{count(MAX_SAMPLES)} samples ({MAX_SAMPLES * period:g} s at this period)",
            key="load.duration")
    return int(samples)


SWEEP_WORKING_SET = 20e6  # [bytes] the chunks in flight and their text (measured: 1-3 MB)
# [bytes per grid point] matplotlib's mesh, colours and drawing of the two panels; measured
# peak RSS less the plot-free run, 1-DOF 1e6 points: PNG 293, SVG 808 (2.25e6 PNG: 293)
PLOT_BYTES_PER_POINT = {"png": 300, "svg": 850}


def sweep_bytes_per_point(columns: int, table: bool = True, plot: str | None = None) -> int:
    """Bytes a sweep holds per grid point: nothing for the streamed rows themselves (each
    chunk is written and dropped, sweep/stream.py); 8 per table cell where the whole table is
    kept (sweep.run_sweep); with a ``plot`` ("png" or "svg") the verdict (1) and margin (8)
    grids and matplotlib's drawing of them (PLOT_BYTES_PER_POINT)."""
    return (8 * columns if table else 0) + (9 + PLOT_BYTES_PER_POINT[plot] if plot else 0)


def sweep_bytes(points: float, columns: int, table: bool = True,
                plot: str | None = None) -> float:
    """Estimated peak bytes of a sweep's results: the working set of the chunks plus what is
    held per point (sweep_bytes_per_point). Measured peak RSS of 1-DOF sweeps streamed to
    CSV or JSON, less the interpreter's 72 MB: 1-3 MB for 1e6 to 5e7 points."""
    return SWEEP_WORKING_SET + points * sweep_bytes_per_point(columns, table, plot)


def check_sweep(points: float, columns: int, table: bool = True,
                plot: str | None = None) -> None:
    """ResourceError where a sweep has more than MAX_SWEEP_POINTS points, or would need
    more than MEMORY_LIMIT (estimated by sweep_bytes)."""
    need = sweep_bytes(points, columns, table, plot)
    if points > MAX_SWEEP_POINTS or need > MEMORY_LIMIT:
        held = f" with --plot .{plot}" if plot else " keeping the table" if table else ""
        raise ResourceError(
            f"--grid: {count(points)} points would need about {human_bytes(need)}{held}; the "
            f"limit is {count(MAX_SWEEP_POINTS)} points and {human_bytes(MEMORY_LIMIT)}",
            key="--grid")


# [s of one core per grid point] of the sweeps that evaluate point by point (planar and URDF
# cases; the 1-DOF grid is vectorised and bounded by its size): measured with --jobs 1 on a
# shared 2-core machine, paper-L 4 ms (sampled at 1 ms: 23 ms), arm6 17 ms (sampled: 170 ms)
SWEEP_POINT_SECONDS = {("planar", False): 0.005, ("planar", True): 0.025,
                       ("urdf", False): 0.02, ("urdf", True): 0.2}
MAX_SWEEP_CPU_SECONDS = 4 * 3600.0  # estimated core-seconds of one point-by-point sweep


def check_sweep_time(points: float, kind: str, sampled: bool) -> None:
    """ResourceError where a point-by-point sweep (planar, URDF) would take more than
    MAX_SWEEP_CPU_SECONDS of one core, estimated by SWEEP_POINT_SECONDS."""
    per_point = SWEEP_POINT_SECONDS.get((kind, sampled))
    if per_point is None:
        return
    need = points * per_point
    if need > MAX_SWEEP_CPU_SECONDS:
        raise ResourceError(
            f"--grid: {count(points)} points of a {kind} case"
            f"{' with [implementation]' if sampled else ''} would take about "
            f"{need / 3600:.3g} h of one core (about {per_point * 1000:g} ms a point); the limit "
            f"is {MAX_SWEEP_CPU_SECONDS / 3600:g} h (--jobs spreads it over cores)", key="--grid")
