"""The paper's figures from a results CSV (matplotlib, no display needed), each as PNG and SVG (mission/style.py).

fig2_path: the path in its vertical plane, and path_3d: in 3D (mission/path_figures.py); fig3_pitch_heave:
pitch and heave, reference and actual, each with its tracking error beneath, and fig3_pickup_zoom: the
same from 5 s before to 10 s after the first pick-up; fig4/fig5: the vertical and horizontal thrusts with
the bank's layout (mission/thrust_figures.py); fig6_U16_11: U16(1,1) (named U16_11 unless the run is the
paper's case, 2.25 kg at 31 s). Every title names the controller, the scenario and the navigation
(mission/run_info.py); the pick-ups (from the sidecar, or an arm unit's grasps) are marked with a legend
entry. With an arm unit's columns, the arm's figures too (mission/arm_figures.py), whose 3D view then
stands for path_3d. `compare` overlays the pitch and heave of two runs.
"""
from pathlib import Path

import numpy as np

from cosim.errors import CosimError

from . import path_figures, style, thrust_figures
from .arm_figures import plot_arm
from .arm_run import has_arm
from .run_info import RunInfo

TRACKING = ("theta", "theta_r", "z", "z_r")
TRACKING_HINT = "record the reference's theta_r and z_r and the vehicle's theta and z (reference.*, vehicle.*)"
ZOOM = (5.0, 10.0)              # s before and after the first pick-up
PAPER_FIG6 = (31.0, 2.25)       # the paper's figure 6: 2.25 kg picked up at t = 31 s
FIG6_SCENARIO = "scenarios/sampling_2p25kg.yaml"


def tracking_signals(run):
    """{"pitch": (reference deg, actual deg, error deg), "heave": (reference m, actual m, error cm)}: the
    error is actual - reference."""
    c = run.require(TRACKING, TRACKING_HINT)
    theta_r, theta = np.degrees(c["theta_r"]), np.degrees(c["theta"])
    return {"pitch": (theta_r, theta, theta - theta_r), "heave": (c["z_r"], c["z"], 100.0 * (c["z"] - c["z_r"]))}


def tracking_axes(fig):
    """Four axes above one another sharing time: pitch, its error, heave, its error."""
    grid = fig.add_gridspec(4, 1, height_ratios=(2.2, 1.0, 2.2, 1.0), hspace=0.12)
    first = fig.add_subplot(grid[0])
    return [first] + [fig.add_subplot(grid[k], sharex=first) for k in (1, 2, 3)]


def _label_axes(axes, zoomed):
    (pitch, e_pitch, heave, e_heave) = axes
    pitch.set_ylabel("pitch theta [deg]")
    e_pitch.set_ylabel("error [deg]")
    heave.set_ylabel("heave z [m] (down)")
    heave.invert_yaxis()
    e_heave.set_ylabel("error [cm]")
    e_heave.set_xlabel("time [s]" + (" (pick-up window)" if zoomed else ""))
    for ax in axes[:-1]:
        ax.tick_params(labelbottom=False)
    for ax in (e_pitch, e_heave):
        ax.axhline(0.0, color="0.5", linewidth=0.6)


def _window(run, window):
    return np.ones(len(run.t), bool) if window is None else (run.t >= window[0]) & (run.t <= window[1])


def _draw_run(axes, run, window, colour=None, label="actual", reference=True):
    """One run's pitch and heave (and the reference) and their errors on the four tracking axes."""
    inside = _window(run, window)
    t = run.t[inside]
    for (ax, e_ax), (name, (ref, act, err)) in zip((axes[:2], axes[2:]), tracking_signals(run).items()):
        if reference:
            ax.plot(t, ref[inside], label="reference", **style.REFERENCE)
        ax.plot(t, act[inside], label=label, **dict(style.ACTUAL, **({"color": colour} if colour else {})))
        unit = "deg" if name == "pitch" else "cm"
        peak = float(np.abs(err[inside]).max())
        e_ax.plot(t, err[inside], label=f"{label} - reference (max |e| {peak:.3g} {unit})",
                  **dict(style.ERROR, **({"color": colour} if colour else {})))


def _finish(axes, run, window):
    for ax in axes:
        style.pickup_lines(ax, [p for p in run.pickups if window is None or window[0] <= p[0] <= window[1]],
                           labelled=ax in (axes[0], axes[2]))
        ax.legend(loc="best", fontsize=7)
    t = run.t[_window(run, window)]
    axes[0].set_xlim(t[0], t[-1])


def tracking_figure(run, window=None):
    """Fig. 3: pitch and heave, reference and actual, each with its error beneath; `window` (start, stop)
    draws only that stretch."""
    plt = style.pyplot()
    fig = plt.figure(figsize=style.TALL)
    axes = tracking_axes(fig)
    _draw_run(axes, run, window)
    _label_axes(axes, window is not None)
    _finish(axes, run, window)
    what = ("Fig. 3: pitch and heave tracking" if window is None else
            f"Fig. 3, zoom on the pick-up: {window[0]:g} to {window[1]:g} s")
    axes[0].set_title(run.title(what), loc="left")
    fig.subplots_adjust(left=0.1, right=0.97, top=0.92, bottom=0.07)
    return fig


def zoom_window(run):
    """(start, stop) from ZOOM before to after the first pick-up, within the run; or None."""
    if not run.pickups:
        return None
    time = run.pickups[0][0]
    return max(run.t[0], time - ZOOM[0]), min(run.t[-1], time + ZOOM[1])


def is_paper_fig6(run):
    return any(abs(t - PAPER_FIG6[0]) < 1e-6 and abs((m or 0) - PAPER_FIG6[1]) < 1e-9 for t, m in run.pickups)


def u16_figure(run):
    """U16(1,1) over time, titled honestly: the paper's Fig. 6 is 2.25 kg at 31 s."""
    plt = style.pyplot()
    fig, ax = plt.subplots(figsize=(style.WIDTH, 4.2))
    ax.plot(run.t, run.find("U16_11"), label="U16(1,1)", **style.U16)
    style.pickup_lines(ax, run.pickups)
    ax.set_xlim(run.t[0], run.t[-1])
    ax.set_xlabel("time [s]")
    ax.set_ylabel("U16(1,1) [kg]")
    ax.legend(loc="lower right")
    what = (f"Fig. 6: U16(1,1), {run.pickup_text}" if is_paper_fig6(run) else
            f"U16(1,1), {run.pickup_text} (the paper's Fig. 6 is 2.25 kg at 31 s: {FIG6_SCENARIO})")
    ax.set_title(run.title(what), loc="left")
    fig.tight_layout()
    return fig


def _has(run, suffixes):
    return all(run.find(s) is not None for s in suffixes)


def figures(run):
    """[(name, make)] of the figures `run`'s columns allow (the arm's are added by plot)."""
    found = []
    if path_figures.has_path(run):
        found.append(("fig2_path", path_figures.vertical_plane_figure))
        if not has_arm(run.header):
            found.append(("path_3d", path_figures.path_3d_figure))
    if _has(run, TRACKING):
        found.append(("fig3_pitch_heave", tracking_figure))
        if run.pickups:
            found.append(("fig3_pickup_zoom", lambda r: tracking_figure(r, zoom_window(r))))
    for name, ids, what in (("fig4_vertical_thrusts", thrust_figures.VERTICAL, "Fig. 4: vertical thrusts"),
                            ("fig5_horizontal_thrusts", thrust_figures.HORIZONTAL, "Fig. 5: horizontal thrusts")):
        if _has(run, [f"f_{i}" for i in ids]):
            found.append((name, lambda r, ids=ids, what=what: thrust_figures.thrust_figure(r, ids, what)))
    if _has(run, ["U16_11"]):
        found.append(("fig6_U16_11" if is_paper_fig6(run) else "U16_11", u16_figure))
    return found


def plot(path, out_dir=None):
    """Write the figures (PNG and SVG) whose columns the CSV has, next to it or in out_dir; return their paths."""
    run = RunInfo.load(path)
    out_dir = Path(out_dir) if out_dir else Path(path).parent
    written = []
    with style.styled():
        for name, make in figures(run):
            written += style.save(make(run), out_dir, run.name, name)
        if has_arm(run.header):
            written += plot_arm(path, out_dir, run.header, run.data, run.meta)
    if not written:
        raise CosimError(f"{str(path)!r} has none of the columns the figures need",
                         hint="record reference.*, vehicle.*, thrusters.f_* and controller.U16_11")
    return written


def compare_figure(a, b):
    """Pitch and heave of runs a and b (RunInfo) with their errors, each labelled by its controller."""
    plt = style.pyplot()
    fig = plt.figure(figsize=style.TALL)
    axes = tracking_axes(fig)
    for run, colour, first in ((a, style.RUNS[0], True), (b, style.RUNS[1], False)):
        _draw_run(axes, run, None, colour, f"{run.controller} ({run.scenario})", reference=first)
    _label_axes(axes, False)
    _finish(axes, a, None)
    conditions = a.navigation if a.navigation == b.navigation else f"{a.navigation} / {b.navigation}"
    axes[0].set_title(f"Pitch and heave: {a.controller} against {b.controller} controller\n"
                      f"{a.scenario} / {b.scenario}, {conditions}", loc="left")
    fig.subplots_adjust(left=0.1, right=0.97, top=0.92, bottom=0.07)
    return fig


def compare(path_a, path_b, out_dir=None):
    """Write compare_<A>_vs_<B> (PNG and SVG) beside A or in out_dir; return the paths."""
    a, b = RunInfo.load(path_a), RunInfo.load(path_b)
    for run in (a, b):
        run.require(TRACKING, TRACKING_HINT + "; --compare needs them in both CSVs")
    with style.styled():
        return style.save(compare_figure(a, b), Path(out_dir) if out_dir else Path(path_a).parent,
                          "compare", f"{a.name}_vs_{b.name}")
