"""The scene the path and arm figures share (mission/path_figures.py, arm_figures.py, arm_scene.py): the
vehicle's box in NED, the 3D axes' limits and labels, the paths in 3D, and the side view in the vertical
plane of a heading.

NED is right-handed with z down; the 3D axes show it as it is by inverting the y and z axes (that is
north, west, up on screen: a rotation of NED, not a mirror image), labelled with NED's own coordinates.
"""
import numpy as np

from fmus.manipulator.kinematics import to_ned

from . import style

VEHICLE_BOX = (0.457, 0.575, 0.254)     # m, L x B x H of the BlueROV2 Heavy (its published outer size), at O'
POSE = ("x", "y", "z", "phi", "theta", "psi")

_CORNERS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)]) / 2.0
_EDGES = [(a, b) for a in range(8) for b in range(a + 1, 8) if np.sum(_CORNERS[a] != _CORNERS[b]) == 1]


def box_segments_ned(eta, size=VEHICLE_BOX):
    """(12, 2, 3) NED end points of the edges of the vehicle's box (L x B x H about O') at eta."""
    corners = to_ned(eta, _CORNERS * np.asarray(size))
    return np.array([(corners[a], corners[b]) for a, b in _EDGES])


def box_front_ned(eta, size=VEHICLE_BOX):
    """(5, 3) NED closed outline of the box's front face (x_body = +L/2), to tell front from back."""
    L, B, H = size
    face = np.array([[L, -B, -H], [L, B, -H], [L, B, H], [L, -B, H], [L, -B, -H]]) / 2.0
    return to_ned(eta, face)


def equal_limits(ax, points, pad=0.15, min_fraction=0.3):
    """Limits of a 3D NED axes holding `points` (n, 3) with equal scale on the three axes (set_box_aspect
    from the ranges); no range shorter than min_fraction of the longest; y and z inverted (see above)."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    points = points[np.all(np.isfinite(points), axis=1)]
    lo, hi = points.min(axis=0) - pad, points.max(axis=0) + pad
    span = hi - lo
    grow = np.maximum(span, min_fraction * span.max()) - span
    lo, hi = lo - grow / 2, hi + grow / 2
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(hi[1], lo[1])
    ax.set_zlim(hi[2], lo[2])
    ax.set_box_aspect(tuple(hi - lo))
    return lo, hi


def label_ned(ax):
    ax.set_xlabel("x north [m]")
    ax.set_ylabel("y east [m]")
    ax.set_zlabel("z down [m]")


def side_coordinates(points, origin, psi):
    """(s, z) of NED points (n, 3) in the vertical plane of heading psi through origin: s along the heading
    (m, forward positive), z the depth (down)."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    s = (points[:, 0] - origin[0]) * np.cos(psi) + (points[:, 1] - origin[1]) * np.sin(psi)
    return s, points[:, 2]


def draw_paths_3d(ax, eta, eta_r=None):
    """The vehicle's path (and the reference) on 3D axes; returns the points drawn."""
    ax.plot(*eta[:, :3].T, color=style.ACTUAL["color"], linewidth=3.0, alpha=0.5, label="vehicle path (O')")
    if eta_r is None:
        return [eta[:, :3]]
    ax.plot(*eta_r[:, :3].T, label="reference path", **style.REFERENCE)
    return [eta[:, :3], eta_r[:, :3]]
