"""The flight path, of every run that records vehicle.x y z phi theta psi: in 3D (NED, z down, drawn as in
mission/arm_figures.py), with the vehicle's box and body axes every few seconds, and in the vertical plane
of the path as the paper's Fig. 2 (z down), with the vehicle's outline and bow axis at the same instants.
The object is where the arm's jaws closed on it (an arm unit's run), else the pick-up point is where the
vehicle (O') was at the first pick-up.
"""
import numpy as np

from fmus.manipulator.kinematics import to_ned

from . import style
from .arm_run import ArmRun, has_arm
from .scene import POSE, box_front_ned, box_segments_ned, draw_paths_3d, equal_limits, label_ned, side_coordinates

AXIS_LENGTH = 0.3           # m, the body axes drawn at each instant
AXIS_COLOURS = ("tab:red", "tab:green", "tab:blue")     # body x (bow), y (starboard), z (down)
GLYPHS = 8                  # about this many instants along the path
SAME_PLACE = 0.15           # m: instants nearer than this share one time label


def pose(run, suffix=""):
    """(n, 6) eta of the vehicle (suffix "") or of the reference (suffix "_r"), or None."""
    columns = [run.find(n + suffix) for n in POSE]
    return None if any(c is None for c in columns) else np.column_stack(columns)


def has_path(run):
    return pose(run) is not None


def interval(duration, count=GLYPHS):
    """A round interval (s) giving about `count` instants over `duration`."""
    raw = max(duration / count, 1e-9)
    return min((step * 10 ** np.floor(np.log10(raw)) for step in (1, 2, 2.5, 5, 10)),
               key=lambda step: abs(step - raw) if step >= raw else np.inf)


def instants(t, every):
    """The rows nearest every multiple of `every` within the run (the first and last row included)."""
    times = np.arange(np.ceil(t[0] / every) * every, t[-1] + 1e-9, every)
    rows = {int(np.argmin(np.abs(t - time))) for time in times} | {0, len(t) - 1}
    return sorted(rows)


def time_labels(t, eta, rows, near=SAME_PLACE):
    """[(rows, "5, 120, 140 s")]: instants at the same place (within `near`) share one label."""
    groups = []
    for k in rows:
        for group in groups:
            if np.linalg.norm(eta[k, :3] - eta[group[0], :3]) < near:
                group.append(k)
                break
        else:
            groups.append([k])
    return [(g, ", ".join(f"{t[k]:g}" for k in g) + " s") for g in groups]


def object_point(run):
    """(NED position (3,), label) of the object: where the arm's jaws closed on it, else the vehicle at the
    first pick-up; or None."""
    if has_arm(run.header):
        found = ArmRun(run.header, run.data, run.name).object_position()
        if found is not None:
            return found[1], "object" if found[2] else "object (missed)"
    if run.pickups:
        eta = pose(run)
        time, mass = run.pickups[0]
        k = int(np.argmin(np.abs(run.t - time)))
        return eta[k, :3], f"pick-up point (O' at {time:g} s, {mass:g} kg)" if mass else "pick-up point"
    return None


def path_plane(eta):
    """(origin, psi) of the vertical plane of the path: through the start, along the horizontal direction
    of the farthest point from it."""
    offset = eta[:, :2] - eta[0, :2]
    far = int(np.argmax(np.hypot(offset[:, 0], offset[:, 1])))
    psi = float(np.arctan2(offset[far, 1], offset[far, 0])) if np.any(offset[far]) else float(eta[0, 5])
    return eta[0, :3], psi


def body_axes_ned(eta, length=AXIS_LENGTH):
    """(3, 2, 3) NED segments of the body axes x, y, z from O' at eta."""
    ends = to_ned(eta, np.eye(3) * length)
    return np.array([(eta[:3], end) for end in ends])


def path_3d_figure(run):
    """The path in 3D with the vehicle (box, body axes) every few seconds and the object."""
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    plt = style.pyplot()
    eta, eta_r = pose(run), pose(run, "_r")
    fig = plt.figure(figsize=style.SQUARE)
    ax = fig.add_subplot(projection="3d")
    points = draw_paths_3d(ax, eta, eta_r)
    every = interval(run.t[-1] - run.t[0])
    rows = instants(run.t, every)
    for k in rows:
        boxes = box_segments_ned(eta[k])
        ax.add_collection3d(Line3DCollection(boxes, colors=["0.45"], linewidths=0.6, alpha=0.6))
        ax.plot(*box_front_ned(eta[k]).T, color="0.3", linewidth=1.2)
        ax.add_collection3d(Line3DCollection(body_axes_ned(eta[k]), colors=AXIS_COLOURS, linewidths=1.6))
        points += [boxes.reshape(-1, 3)]
    for group, text in time_labels(run.t, eta, rows):
        top = to_ned(eta[group[0]], [0.0, 0.0, -0.35])
        ax.text(*top, text, fontsize=7, ha="center", color="0.2")
    handles = ax.get_legend_handles_labels()[0]
    handles += [Line2D([], [], color=c, linewidth=1.6, label=f"body {a} axis") for c, a in
                zip(AXIS_COLOURS, ("x (bow)", "y (starboard)", "z (down)"))]
    handles.append(Line2D([], [], color="0.45", linewidth=1.0, label=f"vehicle box every {every:g} s"))
    found = object_point(run)
    if found is not None:
        ax.scatter(*found[0], color="tab:orange", edgecolor="black", s=60, depthshade=False, zorder=5)
        handles.append(Line2D([], [], color="tab:orange", markeredgecolor="black", marker="o", linestyle="",
                              markersize=8, label=found[1]))
        points.append(found[0][None, :])
    equal_limits(ax, np.vstack(points))
    label_ned(ax)
    ax.yaxis.set_major_locator(MaxNLocator(3))
    ax.view_init(elev=20, azim=-60)
    ax.legend(handles=handles, loc="center left", fontsize=7)
    ax.set_title(run.title("Flight path in 3D (NED, z down)"), loc="left")
    fig.tight_layout()
    return fig


def vertical_plane_figure(run):
    """Fig. 2: the path in its vertical plane (z down), the reference, the vehicle's outline and bow axis
    every few seconds, the start and the object."""
    from matplotlib.collections import LineCollection

    plt = style.pyplot()
    eta, eta_r = pose(run), pose(run, "_r")
    origin, psi = path_plane(eta)
    fig, ax = plt.subplots(figsize=style.SQUARE)
    if eta_r is not None:
        ax.plot(*side_coordinates(eta_r[:, :3], origin, psi), label="reference path", **style.REFERENCE)
    ax.plot(*side_coordinates(eta[:, :3], origin, psi), color=style.ACTUAL["color"], linewidth=2.4, alpha=0.6,
            label="vehicle path (O')")
    every = interval(run.t[-1] - run.t[0])
    rows = instants(run.t, every)
    for n, k in enumerate(rows):
        boxes = box_segments_ned(eta[k]).reshape(-1, 3)
        flat = np.stack(side_coordinates(boxes, origin, psi), axis=1).reshape(-1, 2, 2)
        ax.add_collection(LineCollection(flat, colors=["0.45"], linewidths=0.7,
                                         label=f"vehicle outline every {every:g} s" if n == 0 else None))
        bow = side_coordinates(body_axes_ned(eta[k])[0], origin, psi)
        ax.plot(*bow, color=AXIS_COLOURS[0], linewidth=1.6, label="bow (body x) axis" if n == 0 else None)
    for group, text in time_labels(run.t, eta, rows):         # beneath the group's outlines, clear of them
        s, _ = side_coordinates(eta[group[0], :3], origin, psi)
        _, z = side_coordinates(np.vstack([box_segments_ned(eta[k]).reshape(-1, 3) for k in group]), origin, psi)
        ax.annotate(text, (s[0], z.max()), xytext=(0, -3), textcoords="offset points", fontsize=7, ha="center",
                    va="top", color="0.2")
    found = object_point(run)
    if found is not None:
        s, z = side_coordinates(found[0], origin, psi)
        ax.plot(s, z, "o", color="tab:orange", markeredgecolor="black", markersize=8, label=found[1])
    ax.set_aspect("equal", adjustable="datalim")
    ax.margins(0.08)
    ax.invert_yaxis()
    ax.set_xlabel(f"along the path's heading {int(round(np.degrees(psi)))} deg from north [m] (0: start)")
    ax.set_ylabel("z down [m]")
    ax.legend(loc="upper right")
    ax.set_title(run.title("Fig. 2: the sampling path in its vertical plane"), loc="left")
    fig.tight_layout()
    return fig
