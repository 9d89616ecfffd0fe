"""Pictures of the arm from a results CSV (matplotlib, no display needed).

`<stem>_arm_joints_wrench.png` (and .svg, mission/style.py): the joint angles, and the force and moment of the arm on the vehicle (at O',
body frame FRD) over time; `<stem>_flight_path_3d.png`: the vehicle's path in NED with the reference, and
the vehicle (a box) with its arm at a few instants, the grasp among them, and the object. The arm is drawn
from the recorded joint angles by the unit's own forward kinematics (fmus/manipulator/kinematics.py, M1-M2)
and put in NED by the recorded pose: p_NED = eta[:3] + R_zyx(phi, theta, psi) p_body.
mission/arm_animation.py moves the same drawing over time. The run's arm columns are read by
mission/arm_run.py; the box, the axes and the side view are the shared scene's (mission/scene.py).
"""
from pathlib import Path

import numpy as np

from cosim.observers.recorder import read_results
from fmus.manipulator.kinematics import ArmPose, to_ned

from . import style
from .arm_run import JOINT_NAMES, ArmRun, require_arm
from .scene import (VEHICLE_BOX, box_front_ned, box_segments_ned, draw_paths_3d, equal_limits, label_ned,
                    side_coordinates)

# -- geometry, in NED -------------------------------------------------------------------------------------

def arm_polyline_body(arm, q):
    """(5, 3) body-frame points of the chain: mount (frame 0), shoulder D, elbow C, wrist B, jaw centre."""
    pose = ArmPose(arm, q)
    return np.vstack((pose.p[0], pose.point[1], pose.point[2], pose.point[3], pose.p_jaw))


def arm_polyline_ned(arm, q, eta):
    """(5, 3) NED points of the chain (arm_polyline_body) for the vehicle at eta."""
    return to_ned(eta, arm_polyline_body(arm, q))


def arm_base_ned(arm, q, eta):
    """(2, 3) NED end points of the base housing (link 0's cylinder, from the mount backwards)."""
    pose = ArmPose(arm, q)
    return to_ned(eta, np.vstack((pose.p[0], pose.to_vehicle(0, arm.cyl_end[0]))))


def pick_instants(run, n=8):
    """About n row indices spread along the path (farthest-point sampling on the vehicle's position and,
    weighted less, its heading and the arm's joints), the grasp among them, in time order."""
    step = max(1, len(run) // 400)
    first = run.grasp_index()
    start = 0 if first is None else first
    candidates = np.unique(np.append(np.arange(0, len(run), step), start))
    feature = np.hstack((run.eta[candidates, :3], 0.3 * run.eta[candidates, 5:6], 0.2 * run.q[candidates]))
    distance = np.linalg.norm(feature - feature[np.searchsorted(candidates, start)], axis=1)
    chosen = [int(start)]
    while len(chosen) < min(n, len(run)):
        k = int(np.argmax(distance))
        if distance[k] <= 0.0:
            break
        chosen.append(int(candidates[k]))
        distance = np.minimum(distance, np.linalg.norm(feature - feature[k], axis=1))
    return sorted(set(chosen))


# -- the figures -------------------------------------------------------------------------------------------

def _grasp_lines(ax, run):
    for i, (time, mass) in enumerate(run.grasps):
        ax.axvline(time, label=f"grasp {mass:g} kg at {time:g} s" if i == 0 or mass != run.grasps[0][1] else None,
                   **style.PICKUP)


def joints_wrench_figure(run):
    import matplotlib.pyplot as plt

    fig, (a1, a2, a3) = plt.subplots(3, 1, sharex=True, figsize=(9, 8))
    for j, name in enumerate(JOINT_NAMES):
        a1.plot(run.t, np.degrees(run.q[:, j]), color=style.LINES[j], label=f"q_{j + 1} ({name})")
    a1.set_ylabel("joint angle [deg]")
    for j, (name, dashes) in enumerate(zip(("F_X", "F_Y", "F_Z"), ("-", "--", "-."))):
        a2.plot(run.t, run.wrench[:, j], color=style.LINES[j], linestyle=dashes, label=name)
    a2.set_ylabel("force on vehicle [N]")
    for j, (name, dashes) in enumerate(zip(("F_K", "F_M", "F_N"), ("-", "--", "-."))):
        a3.plot(run.t, run.wrench[:, 3 + j], color=style.LINES[j], linestyle=dashes, label=name)
    a3.set_ylabel("moment on vehicle [N m]")
    a3.set_xlabel("time [s]")
    for ax in (a1, a2, a3):
        _grasp_lines(ax, run)
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize="small")
    a1.set_title(run.title("manipulator joint angles, and its wrench on the vehicle (at O', body frame FRD)"),
                 loc="left")
    a1.set_xlim(run.t[0], run.t[-1])
    fig.tight_layout()
    return fig


def draw_side(ax, run, arm, k, origin, psi, colour, alpha=1.0, width=2.5, gid=None):
    """The vehicle's box, its front face and the arm at row k in a side view (side_coordinates);
    returns the artists [box, front, base, chain]."""
    from matplotlib.collections import LineCollection

    boxes = box_segments_ned(run.eta[k])
    flat = np.stack(side_coordinates(boxes.reshape(-1, 3), origin, psi), axis=1).reshape(-1, 2, 2)
    box = LineCollection(flat, colors=[colour], linewidths=0.8, alpha=0.7 * alpha)
    ax.add_collection(box)
    front, = ax.plot(*side_coordinates(box_front_ned(run.eta[k]), origin, psi), color=colour,
                     linewidth=1.6, alpha=alpha)
    base, = ax.plot(*side_coordinates(arm_base_ned(arm, run.q[k], run.eta[k]), origin, psi), color=colour,
                    linewidth=width + 1.5, alpha=alpha, solid_capstyle="round")
    chain, = ax.plot(*side_coordinates(arm_polyline_ned(arm, run.q[k], run.eta[k]), origin, psi), color=colour,
                     linewidth=width, marker="o", markersize=3, alpha=alpha, gid=gid)
    return [box, front, base, chain]


def flight_path_figure(run, arm=None, instants=None):
    """The 3D figure (and beside it the grasp in a side view); the arm line drawn at row k in the 3D view
    has gid f"arm:{k}" (its get_data_3d() is the chain, arm_polyline_ned)."""
    import matplotlib.pyplot as plt
    from matplotlib import cm
    from matplotlib.lines import Line2D
    from matplotlib.ticker import MaxNLocator
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    from fmus.manipulator.data import ArmData


    arm = ArmData.from_yaml() if arm is None else arm
    instants = pick_instants(run) if instants is None else list(instants)
    obj = run.object_position()
    grasp_row = run.grasp_index()
    fig = plt.figure(figsize=(14, 8))
    grid = fig.add_gridspec(1, 2, width_ratios=(2.4, 1.0))
    ax = fig.add_subplot(grid[0], projection="3d")
    points = draw_paths_3d(ax, run.eta, run.eta_r)
    colours = cm.viridis(np.linspace(0.0, 0.85, max(len(instants), 2)))
    for colour, k in zip(colours, instants):
        at_grasp = k == grasp_row
        colour = "tab:red" if at_grasp else colour
        boxes = box_segments_ned(run.eta[k])
        ax.add_collection3d(Line3DCollection(boxes, colors=[colour], linewidths=1.2 if at_grasp else 0.8,
                                             alpha=0.9 if at_grasp else 0.6))
        front = box_front_ned(run.eta[k])
        ax.plot(*front.T, color=colour, linewidth=2.0 if at_grasp else 1.4, alpha=0.9)
        base = arm_base_ned(arm, run.q[k], run.eta[k])
        ax.plot(*base.T, color=colour, linewidth=4.0, solid_capstyle="round")
        chain = arm_polyline_ned(arm, run.q[k], run.eta[k])
        ax.plot(*chain.T, color=colour, linewidth=2.5, marker="o", markersize=3.5, gid=f"arm:{k}")
        top = to_ned(run.eta[k], [[0.0, 0.0, -VEHICLE_BOX[2] / 2 - 0.15]])[0]
        ax.text(*top, f"{run.t[k]:.0f} s", color=colour, fontsize=8, ha="center")
        points += [boxes.reshape(-1, 3), chain, base]
    handles, _ = ax.get_legend_handles_labels()
    handles.append(Line2D([], [], color=colours[0], marker="o", markersize=3.5, linewidth=2.5,
                          label=f"vehicle (box; thick: front face) and arm at {len(instants)} instants"))
    what = "grasp" if obj is None or obj[2] else "missed grasp"
    if grasp_row is not None and grasp_row in instants:
        handles.append(Line2D([], [], color="tab:red", marker="o", markersize=3.5, linewidth=2.5,
                              label=f"at the {what}, t = {run.t[grasp_row]:.2f} s"))
    marker = "o" if obj is None or obj[2] else "X"
    if obj is not None:
        mass = run.grasps[0][1] if run.grasps else None
        label = f"object ({mass:g} kg)" if obj[2] and mass else ("object" if obj[2] else "object (missed)")
        ax.scatter(*obj[1], color="tab:orange", edgecolor="black", s=80, marker=marker, depthshade=False, zorder=5)
        handles.append(Line2D([], [], color="tab:orange", markeredgecolor="black", marker=marker,
                              linestyle="", markersize=9, label=label))
        points.append(obj[1][None, :])
    equal_limits(ax, np.vstack(points))
    label_ned(ax)
    ax.yaxis.set_major_locator(MaxNLocator(3))
    ax.view_init(elev=18, azim=-60)
    ax.legend(handles=handles, loc="upper right", fontsize="small")
    ax.set_title(run.title("flight path, vehicle and manipulator (NED, z down)"))

    side = fig.add_subplot(grid[1])
    k = grasp_row if grasp_row is not None else instants[len(instants) // 2]
    origin, psi = (obj[1] if obj is not None else run.eta[k, :3]), run.eta[k, 5]
    for dt in (-10.0, -5.0, 5.0, 10.0):
        ghost = run.row(run.t[k] + dt)
        if ghost != k:
            draw_side(side, run, arm, ghost, origin, psi, "tab:gray", alpha=0.45, width=1.8)
    draw_side(side, run, arm, k, origin, psi, "tab:red")
    if obj is not None:
        side.plot(0.0, obj[1][2], marker=marker, color="tab:orange", markeredgecolor="black", markersize=11,
                  linestyle="")
    side.margins(0.08)
    side.autoscale_view()
    side.set_aspect("equal", adjustable="box")
    side.invert_yaxis()
    side.grid(True, alpha=0.3)
    side.set_xlabel(f"forward along the heading psi = {np.degrees(psi):.0f} deg [m] (0: the object)")
    side.set_ylabel("z down [m]")
    side.set_title(f"side view at the {what}, t = {run.t[k]:.2f} s\n(grey: t -10, -5, +5, +10 s)", fontsize=10)
    fig.tight_layout()
    return fig


def plot_arm(path, out_dir=None, header=None, data=None, meta=None):
    """Write the two arm figures of a results CSV as PNG and SVG (beside it, or in out_dir); return their
    paths. `header`, `data` and `meta` spare reading the file again when the caller has them
    (mission/figures.py)."""
    from .run_info import RunInfo

    if header is None or data is None:
        header, data, meta = read_results(path)
    require_arm(header, path)
    name = Path(path).stem
    run = ArmRun(header, data, name, RunInfo(header, data, meta, name).subtitle())
    out_dir = Path(out_dir) if out_dir else Path(path).parent
    written = []
    with style.styled():
        for name, make in (("arm_joints_wrench", joints_wrench_figure), ("flight_path_3d", flight_path_figure)):
            written += style.save(make(run), out_dir, run.name, name)
    return written
