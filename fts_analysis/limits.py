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
MAX_SIMULATION_SECONDS = 600.0  # wall clock of one integration; then it stops, reported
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


def sweep_bytes_per_point(columns: int, axes: int, as_json: bool = False) -> int:
    """Peak bytes per grid point of a sweep that keeps its table: the grid points and the
    table of float64 (each twice while chunks are joined) and, for --json, the rows as
    Python floats (32 B) and JSON text (about 32 B) per cell. Measured peak resident memory
    per point (1-DOF, 13 columns, 2 axes): 205 B for 2e6 points to CSV (estimate 240 B),
    1040 B for 2e5 points with --json (estimate 1072 B)."""
    held = 8 * 2 * (columns + axes)
    return held + (64 * columns if as_json else 0)


def check_sweep(points: float, columns: int, axes: int, as_json: bool = False) -> None:
    """ResourceError where a sweep has more than MAX_SWEEP_POINTS points, or would need
    more than MEMORY_LIMIT (estimated by sweep_bytes_per_point)."""
    need = points * sweep_bytes_per_point(columns, axes, as_json)
    if points > MAX_SWEEP_POINTS or need > MEMORY_LIMIT:
        raise ResourceError(
            f"--grid: {count(points)} points would need about {human_bytes(need)}"
            f"{' with --json' if as_json else ''}; the limit is {count(MAX_SWEEP_POINTS)} points "
            f"and {human_bytes(MEMORY_LIMIT)}", key="--grid")
