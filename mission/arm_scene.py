"""The animated scene of an arm run (mission/arm_animation.py): a 3D view (NED, z down: mission/arm_figures.py)
of the vehicle's box and the arm, with the path flown so far and the object, following the vehicle (a 1.4 m
cube about a point below its front), and beside it a side view of the whole window in the vertical plane of
the vehicle's heading at the grasp. The legend is the figure's, beneath the 3D view, clear of the scene.

`render(k)` draws the row k of the run and returns the frame as an (H, W, 3) uint8 array. What does not move
(the side view's axes, the faint path, the legend) is drawn once, and each frame restores it and draws the
3D view and the moving artists on top (Agg blitting): the side view's ticks and labels cost nothing per
frame.
"""
import numpy as np

from . import arm_figures as af
from . import scene

FOLLOW = 1.4                # m, the side of the cube the 3D view shows, following the vehicle
FOCUS = (0.15, 0.0, 0.2)    # m, its centre in the body frame: below the front, where the arm works
DPI = 100
SIZE = (11.0, 5.6)          # in: 1100 x 560 pixels, both even (as H.264's yuv420p needs)


class ArmScene:
    """The figure of an arm run's window [lo, hi] (rows `inside`), ready to render any of its rows."""

    def __init__(self, run, arm, lo, hi):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        self.run, self.arm, self.lo, self.hi = run, arm, lo, hi
        self.inside = slice(run.row(lo), run.row(hi) + 1)
        self.obj = run.object_position()
        self.mass = run.grasps[0][1] if run.grasps else None
        self.first_grasp = run.grasps[0][0] if run.grasps else None
        self.held = run.grasped if run.grasped is not None else run.held_mass
        grasp_row = run.grasp_index()
        k_side = grasp_row if grasp_row is not None and lo <= run.t[grasp_row] <= hi else \
            (self.inside.start + self.inside.stop) // 2
        self.origin = self.obj[1] if self.obj is not None else run.eta[k_side, :3]
        self.psi = run.eta[k_side, 5]
        self.fig = plt.figure(figsize=SIZE, dpi=DPI)
        grid = self.fig.add_gridspec(1, 2, width_ratios=(1.2, 1.0))
        self.ax = self.fig.add_subplot(grid[0], projection="3d")
        self.side = self.fig.add_subplot(grid[1])
        self.title = self.fig.suptitle("", fontsize=12, animated=True)
        self._moving = [self.title]
        self._build_3d()
        self._build_side()
        self.fig.subplots_adjust(left=0.02, right=0.98, bottom=0.16, top=0.9, wspace=0.1)
        self._background = None

    def close(self):
        from matplotlib import pyplot as plt
        plt.close(self.fig)

    def carried(self, k):
        return self.obj is not None and self.obj[2] and self.held is not None and self.held[k] > 0.5 and \
            self.run.ee is not None

    def object_at(self, k):
        return self.run.ee[k] if self.carried(k) else self.obj[1]

    def _moves(self, artist):
        artist.set_animated(True)
        self._moving.append(artist)
        return artist

    def _build_3d(self):
        from matplotlib.ticker import MaxNLocator
        from mpl_toolkits.mplot3d.art3d import Line3DCollection

        ax, run, inside, obj = self.ax, self.run, self.inside, self.obj
        ax.plot(*run.eta[inside, :3].T, color="tab:blue", linewidth=1.0, alpha=0.25, axlim_clip=True)
        reference = [] if run.eta_r is None else ax.plot(
            *run.eta_r[inside, :3].T, color="black", linestyle="--", linewidth=0.8, alpha=0.6,
            label="reference path", axlim_clip=True)
        self.trail, = ax.plot([], [], [], color="tab:blue", linewidth=2.0, label="vehicle path (O')",
                              axlim_clip=True)
        self.box = Line3DCollection(scene.box_segments_ned(run.eta[inside.start]), colors=["tab:gray"],
                                    linewidths=1.0)
        ax.add_collection3d(self.box, autolim=False)
        self.front, = ax.plot([], [], [], color="tab:gray", linewidth=2.0, label="vehicle (box; thick: front face)")
        self.base, = ax.plot([], [], [], color="tab:red", linewidth=4.5, solid_capstyle="round")
        self.chain, = ax.plot([], [], [], color="tab:red", linewidth=2.8, marker="o", markersize=4, label="arm")
        missed = obj is not None and not obj[2]
        self.marker = "X" if missed else "o"
        label = "object (missed)" if missed else f"object ({self.mass:g} kg)" if self.mass else "object"
        self.thing, = ax.plot([], [], [], linestyle="", marker=self.marker, color="tab:orange",
                              markeredgecolor="black", markersize=10, label=label, axlim_clip=True)
        scene.label_ned(ax)
        ax.set_box_aspect((1.0, 1.0, 1.0))
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_locator(MaxNLocator(4))
        ax.view_init(elev=18, azim=-60)
        handles = [h for h in (self.trail, self.front, self.chain, self.thing) if obj is not None or h is not self.thing]
        self.fig.legend(handles=handles + reference, loc="lower center", bbox_to_anchor=(0.28, 0.0), ncol=3,
                        fontsize="small", frameon=False)

    def _build_side(self):
        from matplotlib.collections import LineCollection

        side, run, inside = self.side, self.run, self.inside
        s_path, z_path = scene.side_coordinates(run.eta[inside, :3], self.origin, self.psi)
        side.plot(s_path, z_path, color="tab:blue", linewidth=1.0, alpha=0.25)
        self.side_trail, = side.plot([], [], color="tab:blue", linewidth=2.0)
        self.side_box = LineCollection([], colors=["tab:gray"], linewidths=1.0)
        side.add_collection(self.side_box)
        self.side_front, = side.plot([], [], color="tab:gray", linewidth=2.0)
        self.side_base, = side.plot([], [], color="tab:red", linewidth=4.5, solid_capstyle="round")
        self.side_chain, = side.plot([], [], color="tab:red", linewidth=2.8, marker="o", markersize=4)
        self.side_thing, = side.plot([], [], linestyle="", marker=self.marker, color="tab:orange",
                                     markeredgecolor="black", markersize=10)
        for artist in (self.side_trail, self.side_box, self.side_front, self.side_base, self.side_chain,
                       self.side_thing):
            self._moves(artist)
        s_all, z_all = scene.side_coordinates(self._extent(), self.origin, self.psi)
        pad = 0.1
        side.set_xlim(s_all.min() - pad, s_all.max() + pad)
        side.set_ylim(z_all.max() + pad, z_all.min() - pad)
        side.set_aspect("equal", adjustable="box")
        side.grid(True, alpha=0.3)
        side.set_xlabel(f"forward along psi = {round(np.degrees(self.psi))} deg [m] (0: the object)")
        side.set_ylabel("z down [m]")
        side.set_title("side view", fontsize=10)

    def _extent(self):
        """Every point drawn in the window (60 instants): the side view's fixed limits."""
        run, inside, arm = self.run, self.inside, self.arm
        sample = np.unique(np.linspace(inside.start, inside.stop - 1, 60).astype(int))
        extent = [run.eta[inside, :3]] + [scene.box_segments_ned(run.eta[k]).reshape(-1, 3) for k in sample]
        extent += [af.arm_polyline_ned(arm, run.q[k], run.eta[k]) for k in sample]
        if self.obj is not None:
            extent += [self.object_at(k)[None, :] for k in sample]
        return np.vstack(extent)

    def phase(self, t, k, spacing):
        """What the title says beside the time: before, at or after the grasp (`spacing`: between frames)."""
        if self.first_grasp is None:
            return "missed grasp" if self.obj is not None and not self.obj[2] else ""
        if abs(t - self.first_grasp) < 0.5 * spacing + 1e-9 or abs(t - self.first_grasp) < 0.25:
            return f"grasp, {self.mass:g} kg"
        if t < self.first_grasp:
            return "before the grasp"
        return f"after the grasp, holding {self.mass:g} kg" if self.carried(k) else "after the grasp"

    def _follow(self, eta):
        """The 3D view: a cube of side FOLLOW about a point below the front of the vehicle."""
        c, h = af.to_ned(eta, [FOCUS])[0], FOLLOW / 2
        self.ax.set_xlim(c[0] - h, c[0] + h)
        self.ax.set_ylim(c[1] + h, c[1] - h)
        self.ax.set_zlim(c[2] + h, c[2] - h)

    def _update(self, k, what):
        run, arm, eta = self.run, self.arm, self.run.eta[k]
        origin, psi = self.origin, self.psi
        self._follow(eta)
        segments = scene.box_segments_ned(eta)
        self.box.set_segments(segments)
        self.front.set_data_3d(*scene.box_front_ned(eta).T)
        self.base.set_data_3d(*af.arm_base_ned(arm, run.q[k], eta).T)
        points = af.arm_polyline_ned(arm, run.q[k], eta)
        self.chain.set_data_3d(*points.T)
        path_so_far = run.eta[self.inside.start:k + 1, :3]
        self.trail.set_data_3d(*path_so_far.T)
        self.side_trail.set_data(*scene.side_coordinates(path_so_far, origin, psi))
        flat = np.stack(scene.side_coordinates(segments.reshape(-1, 3), origin, psi), axis=1).reshape(-1, 2, 2)
        self.side_box.set_segments(flat)
        self.side_front.set_data(*scene.side_coordinates(scene.box_front_ned(eta), origin, psi))
        self.side_base.set_data(*scene.side_coordinates(af.arm_base_ned(arm, run.q[k], eta), origin, psi))
        self.side_chain.set_data(*scene.side_coordinates(points, origin, psi))
        if self.obj is not None:
            where = self.object_at(k)
            self.thing.set_data_3d(*where[:, None])
            self.side_thing.set_data(*scene.side_coordinates(where, origin, psi))
        self.title.set_text(f"{run.name}: manipulator, t = {run.t[k]:6.2f} s" + (f"  ({what})" if what else ""))

    def render(self, k, what=""):
        """The frame of row k, `what` beside the time in the title: an (H, W, 3) uint8 array."""
        canvas = self.fig.canvas
        if self._background is None:             # everything but the 3D view and what moves, once
            self.ax.set_visible(False)
            canvas.draw()
            self._background = canvas.copy_from_bbox(self.fig.bbox)
            self.ax.set_visible(True)
        self._update(k, what)
        canvas.restore_region(self._background)
        self.fig.draw_artist(self.ax)
        for artist in self._moving:
            self.fig.draw_artist(artist)
        return np.asarray(canvas.buffer_rgba())[:, :, :3].copy()
