"""Spatial vector algebra (Featherstone, Rigid Body Dynamics Algorithms, 2008, ch. 2) in Fossen's order:
a motion vector V = [v; omega] (the velocity of the reference point, the angular velocity), a force
vector f = [F; M] (the force, its moment about the reference point), like the vehicle's nu and wrench.
The arm's dynamics keep every vector at O' in the vehicle's body frame (fmus/manipulator/dynamics.py),
so the one transform needed is an inertia's, from the point where it is given to O'. Loops, not BLAS:
these are `@kernel`s (fmus/common/jit.py) on 3- and 6-vectors.
"""
import numpy as np

from .jit import kernel


@kernel
def cross(a, b):
    """a x b for 3-vectors."""
    return np.array((a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]))


@kernel
def mat3vec(R, x):
    """R x for a 3 x 3 matrix R and a 3-vector x."""
    return np.array((R[0, 0] * x[0] + R[0, 1] * x[1] + R[0, 2] * x[2],
                     R[1, 0] * x[0] + R[1, 1] * x[1] + R[1, 2] * x[2],
                     R[2, 0] * x[0] + R[2, 1] * x[1] + R[2, 2] * x[2]))


@kernel
def crm_times(V, W):
    """V x W for motion vectors [v; w] (Featherstone 2.31 in Fossen's order): [w x W_v + v x W_w; w x W_w]."""
    out = np.empty(6)
    out[:3] = cross(V[3:], W[:3]) + cross(V[:3], W[3:])
    out[3:] = cross(V[3:], W[3:])
    return out


@kernel
def crf_times(V, f):
    """V x* f for a motion vector V and a force vector f = [F; M] (Featherstone 2.32): [w x F; w x M + v x F]."""
    out = np.empty(6)
    out[:3] = cross(V[3:], f[:3])
    out[3:] = cross(V[3:], f[3:]) + cross(V[:3], f[:3])
    return out


@kernel
def shift_inertia(M_b, b):
    """An inertia (or added mass) given at the point b, at O': X^T M_b X, X = [[1, -S(b)], [0, 1]] (the
    velocity at b is v + omega x b): the transform of a spatial inertia."""
    X = np.eye(6)
    X[0, 4] = b[2]
    X[0, 5] = -b[1]
    X[1, 3] = -b[2]
    X[1, 5] = b[0]
    X[2, 3] = b[1]
    X[2, 4] = -b[0]
    MX = np.zeros((6, 6))
    for i in range(6):
        for j in range(6):
            for k in range(6):
                MX[i, j] += M_b[i, k] * X[k, j]
    out = np.zeros((6, 6))
    for i in range(6):
        for j in range(6):
            for k in range(6):
                out[i, j] += X[k, i] * MX[k, j]
    return out
