"""Step-response figure: simulated vs desired per task axis, as in the paper's Figs. 6-8."""

from __future__ import annotations

from fts_analysis.simulation import SimulationResult

UNITS = {"x": "m", "y": "m", "z": "m", "phi": "rad", "rx": "rad", "ry": "rad", "rz": "rad"}
WRENCH_NAMES = {1: ("F_b",), 3: ("f_x [N]", "f_y [N]", "m_z [N m]"),
                6: ("f_x [N]", "f_y [N]", "f_z [N]", "m_x [N m]", "m_y [N m]", "m_z [N m]")}


def response_figure(result: SimulationResult, title: str = ""):
    """One panel per axis: offset from x_0 of the pose (solid), the set-point x_d (dashed) and
    the desired impedance (19) (dotted); a last panel with the base sensor reading F_b.

    Returns
    -------
    matplotlib.figure.Figure
    """
    from matplotlib.figure import Figure

    count = len(result.axes)
    fig = Figure(figsize=(7.0, 2.2 * (count + 1)), layout="constrained")
    panels = fig.subplots(count + 1, 1, sharex=True, squeeze=False)[:, 0]
    for i, axis in enumerate(result.axes):
        ax = panels[i]
        ax.plot(result.t, result.pose[:, i] - result.x0[i], "-", label=f"{axis} simulated")
        ax.plot(result.t, result.setpoint[:, i] - result.x0[i], "--", label=f"{axis}_d set-point")
        ax.plot(result.t, result.desired_pose[:, i] - result.x0[i], ":", color="black",
                label=f"{axis} desired (19)")
        ax.set_ylabel(f"{axis} - {axis}0 [{UNITS.get(axis, 'm')}]")
        ax.grid(True, alpha=0.3)
        ax.legend(loc="best", fontsize="small")
    wrench = panels[-1]
    size = result.base_wrench.shape[1]
    names = WRENCH_NAMES.get(size, tuple(f"F_b[{j}]" for j in range(size)))
    for j in range(size):
        wrench.plot(result.t, result.base_wrench[:, j], label=names[j])
    wrench.set_ylabel("base sensor F_b")
    wrench.set_xlabel("time [s]")
    wrench.grid(True, alpha=0.3)
    wrench.legend(loc="best", fontsize="small")
    fig.suptitle(title or "step response")
    if not result.success:
        fig.text(0.5, 0.01, result.message, ha="center", color="red")
    return fig
