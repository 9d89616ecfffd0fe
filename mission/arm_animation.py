"""An animation of the arm from a results CSV: approach, grasp and retreat (`python -m cosim plot --animate`).

A 3D view (NED, z down: mission/arm_figures.py) of the vehicle's box and the arm moving, with the path
flown so far and the object, following the vehicle (a 1.4 m cube about a point below its front), and beside
it a side view of the whole window in the vertical plane of the vehicle's heading at the grasp. The window
is from 30 s before to 30 s after the first grasp (the whole run when there is none); about `fps` frames
per simulated second, at most 400 (then fewer, spread over the window); the frames are played at `fps`.
MP4 (FFMpegWriter) when ffmpeg is on the PATH, a GIF (PillowWriter) otherwise. The object is drawn where
the jaws closed on it, and in the jaws while they hold it.
"""
import shutil
from pathlib import Path

import numpy as np

from cosim.errors import CosimError
from cosim.recorder import read_results

from . import arm_figures as af

WINDOW = 30.0           # s before and after the first grasp
MAX_FRAMES = 400
DPI = 100
FOLLOW = 1.4            # m, the side of the cube the 3D view shows, following the vehicle
FOCUS = (0.15, 0.0, 0.2)    # m, its centre in the body frame: below the front, where the arm works
FORMATS = ("mp4", "gif")


def window(run, start=None, stop=None):
    """(start, stop) in s: the given ones, else the first grasp +- WINDOW (the whole run without one),
    within the run."""
    t0, t1 = float(run.t[0]), float(run.t[-1])
    if run.grasps:
        centre = run.grasps[0][0]
        lo, hi = max(t0, centre - WINDOW), min(t1, centre + WINDOW)
    else:
        lo, hi = t0, t1
    lo = lo if start is None else float(start)
    hi = hi if stop is None else float(stop)
    if not (t0 <= lo < hi <= t1):
        raise CosimError(f"the animation window [{lo:g}, {hi:g}] s is not inside the run [{t0:g}, {t1:g}] s "
                         "or is empty", hint="give --start and --stop with start < stop inside the run")
    return lo, hi


def frame_times(start, stop, fps, max_frames=MAX_FRAMES):
    """About fps frames per simulated second from start to stop (both included), at most max_frames."""
    if fps <= 0:
        raise CosimError(f"frames per second must be > 0, got {fps:g}")
    count = int(np.clip(round((stop - start) * fps) + 1, 2, max(2, max_frames)))
    return np.linspace(start, stop, count)


def _format(out, fmt):
    suffix = None if out is None else Path(out).suffix.lower().lstrip(".")
    if suffix in FORMATS:
        if fmt is not None and fmt != suffix:
            raise CosimError(f"the animation {str(out)!r} cannot be written as {fmt!r}", hint=f"name it .{fmt}")
        fmt = suffix
    if fmt is None:
        fmt = "mp4" if shutil.which("ffmpeg") else "gif"
    if fmt not in FORMATS:
        raise CosimError(f"unknown animation format {fmt!r}", hint="mp4 or gif")
    if fmt == "mp4" and not shutil.which("ffmpeg"):
        raise CosimError("an MP4 needs ffmpeg, which is not on the PATH", hint="install ffmpeg, or write a .gif")
    return fmt


def animate(path, out=None, start=None, stop=None, fps=10, fmt=None, max_frames=MAX_FRAMES, arm=None):
    """Write the animation of the results CSV `path` and return its path: to `out`, a file named .mp4 or
    .gif, or else a folder (default: beside the CSV), as <stem>_arm_animation.mp4 or .gif. `fmt` "mp4" or
    "gif" forces the format (default: out's suffix, else MP4 when ffmpeg is found)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib import animation
    from matplotlib.collections import LineCollection
    from matplotlib.ticker import MaxNLocator
    from mpl_toolkits.mplot3d.art3d import Line3DCollection

    from fmus.manipulator.data import ArmData

    header, data, _ = read_results(path)
    af.require_arm(header, path)
    run = af.ArmRun(header, data, Path(path).stem)
    arm = ArmData.from_yaml() if arm is None else arm
    fmt = _format(out, fmt)
    if out is None or Path(out).suffix.lower().lstrip(".") not in FORMATS:      # a folder
        out = (Path(out) if out is not None else Path(path).parent) / f"{run.name}_arm_animation.{fmt}"
    out = Path(out)
    out.parent.mkdir(parents=True, exist_ok=True)
    lo, hi = window(run, start, stop)
    times = frame_times(lo, hi, fps, max_frames)
    rows = [run.row(t) for t in times]
    inside = slice(run.row(lo), run.row(hi) + 1)

    obj = run.object_position()
    grasp_row = run.grasp_index()
    mass = run.grasps[0][1] if run.grasps else None
    held = run.grasped if run.grasped is not None else run.held_mass
    k_side = grasp_row if grasp_row is not None and lo <= run.t[grasp_row] <= hi else rows[len(rows) // 2]
    origin = obj[1] if obj is not None else run.eta[k_side, :3]
    psi = run.eta[k_side, 5]

    def carried(k):
        return obj is not None and obj[2] and held is not None and held[k] > 0.5 and run.ee is not None

    def object_at(k):
        return run.ee[k] if carried(k) else obj[1]

    # the extent of everything drawn in the window: the side view's fixed limits
    sample = np.unique(np.linspace(inside.start, inside.stop - 1, 60).astype(int))
    extent = [run.eta[inside, :3]] + [af.box_segments_ned(run.eta[k]).reshape(-1, 3) for k in sample]
    extent += [af.arm_polyline_ned(arm, run.q[k], run.eta[k]) for k in sample]
    if obj is not None:
        extent += [object_at(k)[None, :] for k in sample]
    extent = np.vstack(extent)

    fig = plt.figure(figsize=(11, 5.6))
    grid = fig.add_gridspec(1, 2, width_ratios=(1.2, 1.0))
    ax = fig.add_subplot(grid[0], projection="3d")
    side = fig.add_subplot(grid[1])
    title = fig.suptitle("", fontsize=12)

    ax.plot(*run.eta[inside, :3].T, color="tab:blue", linewidth=1.0, alpha=0.25, axlim_clip=True)
    reference = [] if run.eta_r is None else ax.plot(
        *run.eta_r[inside, :3].T, color="black", linestyle="--", linewidth=0.8, alpha=0.6, label="reference path",
        axlim_clip=True)
    trail, = ax.plot([], [], [], color="tab:blue", linewidth=2.0, label="vehicle path (O')", axlim_clip=True)
    box = Line3DCollection(af.box_segments_ned(run.eta[rows[0]]), colors=["tab:gray"], linewidths=1.0)
    ax.add_collection3d(box, autolim=False)
    front, = ax.plot([], [], [], color="tab:gray", linewidth=2.0, label="vehicle (box; thick: front face)")
    base, = ax.plot([], [], [], color="tab:red", linewidth=4.5, solid_capstyle="round")
    chain, = ax.plot([], [], [], color="tab:red", linewidth=2.8, marker="o", markersize=4, label="arm")
    obj_label = ("object (missed)" if obj is not None and not obj[2] else
                 f"object ({mass:g} kg)" if mass else "object")
    marker = "X" if obj is not None and not obj[2] else "o"
    thing, = ax.plot([], [], [], linestyle="", marker=marker, color="tab:orange", markeredgecolor="black",
                     markersize=10, label=obj_label, axlim_clip=True)
    af.label_ned(ax)
    ax.set_box_aspect((1.0, 1.0, 1.0))
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(4))
    ax.view_init(elev=18, azim=-60)
    handles = [h for h in (trail, front, chain, thing) if obj is not None or h is not thing]
    ax.legend(handles=handles + reference, loc="upper left", fontsize="small")

    s_path, z_path = af.side_coordinates(run.eta[inside, :3], origin, psi)
    side.plot(s_path, z_path, color="tab:blue", linewidth=1.0, alpha=0.25)
    side_trail, = side.plot([], [], color="tab:blue", linewidth=2.0)
    side_box = LineCollection([], colors=["tab:gray"], linewidths=1.0)
    side.add_collection(side_box)
    side_front, = side.plot([], [], color="tab:gray", linewidth=2.0)
    side_base, = side.plot([], [], color="tab:red", linewidth=4.5, solid_capstyle="round")
    side_chain, = side.plot([], [], color="tab:red", linewidth=2.8, marker="o", markersize=4)
    side_thing, = side.plot([], [], linestyle="", marker=marker, color="tab:orange", markeredgecolor="black",
                            markersize=10)
    s_all, z_all = af.side_coordinates(extent, origin, psi)
    pad = 0.1
    side.set_xlim(s_all.min() - pad, s_all.max() + pad)
    side.set_ylim(z_all.max() + pad, z_all.min() - pad)
    side.set_aspect("equal", adjustable="box")
    side.grid(True, alpha=0.3)
    side.set_xlabel(f"forward along psi = {np.degrees(psi):.0f} deg [m] (0: the object)")
    side.set_ylabel("z down [m]")
    side.set_title("side view", fontsize=10)

    first_grasp = run.grasps[0][0] if run.grasps else None

    def phase(t, k):
        if first_grasp is None:
            return "missed grasp" if obj is not None and not obj[2] else ""
        if abs(t - first_grasp) < 0.5 * (times[1] - times[0]) + 1e-9 or abs(t - first_grasp) < 0.25:
            return f"grasp, {mass:g} kg"
        if t < first_grasp:
            return "before the grasp"
        return f"after the grasp, holding {mass:g} kg" if carried(k) else "after the grasp"

    def follow(eta):
        """The 3D view: a cube of side FOLLOW about a point below the front of the vehicle."""
        c, h = af.to_ned(eta, [FOCUS])[0], FOLLOW / 2
        ax.set_xlim(c[0] - h, c[0] + h)
        ax.set_ylim(c[1] + h, c[1] - h)
        ax.set_zlim(c[2] + h, c[2] - h)

    def draw(t, k):
        eta = run.eta[k]
        follow(eta)
        segments = af.box_segments_ned(eta)
        box.set_segments(segments)
        front.set_data_3d(*af.box_front_ned(eta).T)
        base.set_data_3d(*af.arm_base_ned(arm, run.q[k], eta).T)
        points = af.arm_polyline_ned(arm, run.q[k], eta)
        chain.set_data_3d(*points.T)
        path_so_far = run.eta[inside.start:k + 1, :3]
        trail.set_data_3d(*path_so_far.T)
        side_trail.set_data(*af.side_coordinates(path_so_far, origin, psi))
        flat = np.stack(af.side_coordinates(segments.reshape(-1, 3), origin, psi), axis=1).reshape(-1, 2, 2)
        side_box.set_segments(flat)
        side_front.set_data(*af.side_coordinates(af.box_front_ned(eta), origin, psi))
        side_base.set_data(*af.side_coordinates(af.arm_base_ned(arm, run.q[k], eta), origin, psi))
        side_chain.set_data(*af.side_coordinates(points, origin, psi))
        if obj is not None:
            where = object_at(k)
            thing.set_data_3d(*where[:, None])
            side_thing.set_data(*af.side_coordinates(where, origin, psi))
        what = phase(t, k)
        title.set_text(f"{run.name}: manipulator, t = {run.t[k]:6.2f} s" + (f"  ({what})" if what else ""))

    writer = (animation.FFMpegWriter(fps=fps, metadata={"title": f"{run.name} manipulator"})
              if fmt == "mp4" else animation.PillowWriter(fps=fps))
    fig.subplots_adjust(left=0.02, right=0.98, bottom=0.1, top=0.9, wspace=0.1)
    try:
        with writer.saving(fig, str(out), dpi=DPI):
            for t, k in zip(times, rows):
                draw(t, k)
                writer.grab_frame()
    finally:
        plt.close(fig)
    return out
