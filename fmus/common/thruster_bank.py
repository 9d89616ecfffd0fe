"""Thruster geometry, propeller characteristic and driver dynamics (for thrusters, allocator, observer).

Eq numbers are those of the paper (Jordan and Bustamante): F_t = B f (13), n = C^-1(f) (14), n = G(s) n_r
realised as the state model (33)-(34) (eq 15, garbled in print, read as a linear driver with unit DC gain:
docs/thrusters.md), f_r = C(n_r) (16). Units: N, N m, rpm, s.
C(n), C^-1(f) (scalar), the driver's sampled step and its limited form (the true rpm held inside the rpm
limits, with anti-windup of the driver state) are `@kernel`s (fmus/common/jit.py), which the
compiled steps of the thrusters and the observer call; PropellerCharacteristic applies C and C^-1
element-wise to arrays of any shape.
"""
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .data_files import load_plain, own_file
from .jit import kernel
from .linalg import matvec
from .matrix_exp import expm

DATA_FILE = own_file(Path(__file__).with_name("bluerov2_heavy_thrusters.yaml"))   # JSON inside an FMU


def configuration_matrix(positions, directions):
    """B (6 x n), column j = [d_j; r_j x d_j], so that F_t = B f (13); each d_j is normalised first."""
    r = np.asarray(positions, dtype=float)
    d = np.asarray(directions, dtype=float)
    d = d / np.linalg.norm(d, axis=1, keepdims=True)
    return np.vstack([d.T, np.cross(r, d).T])


def right_pseudo_inverse(B):
    """B^+ = B^T (B B^T)^-1 (eqs 13 and 36); B must have full row rank."""
    B = np.asarray(B, dtype=float)
    return np.linalg.solve(B @ B.T, B).T


@kernel
def thrust_of(n, k_fwd, k_rev):
    """f = C(n) (16): k_fwd n|n| for n >= 0, k_rev n|n| for n < 0."""
    return (k_fwd if n >= 0.0 else k_rev) * n * abs(n)


@kernel
def rpm_of(f, k_fwd, k_rev):
    """n = C^-1(f) = sign(f) sqrt(|f|/k) (14); exact at f = 0."""
    root = math.sqrt(abs(f) / (k_fwd if f >= 0.0 else k_rev))
    return -root if f < 0.0 else root


@kernel
def driver_step(x, Phi, Gamma, n_r):
    """x <- Phi x + Gamma n_r (33)-(34) sampled with n_r held, in place for every row of x (n, order)."""
    for i in range(x.shape[0]):
        x_next = matvec(Phi, x[i])
        for j in range(x_next.shape[0]):
            x[i, j] = x_next[j] + Gamma[j] * n_r[i]


@kernel
def driver_step_limited(x, Phi, Gamma, n_r, n_min, n_max, rate_x, rate_r):
    """driver_step, then the true rpm n = x_1 of every row held inside [n_min, n_max] (anti-windup).

    A row whose n ends the step beyond a limit is set to the limit, and, when its rate
    n' = rate_x . x + rate_r n_r (rate_x = c^T A, rate_r = c^T b, n_r held) still points outwards, x_2 is
    moved so that n' = 0 (in observable canonical form rate_x[1] = 1: x_2 is the only other state that
    n' sees). With n_r at the limit that is the driver's equilibrium there. Order 1 has no x_2: its rate,
    (n_r - n)/tau, cannot point outwards once n_r is clipped. A row inside the limits is left untouched.
    """
    driver_step(x, Phi, Gamma, n_r)
    for i in range(x.shape[0]):
        if x[i, 0] > n_max:
            bound, sign = n_max, 1.0
        elif x[i, 0] < n_min:
            bound, sign = n_min, -1.0
        else:
            continue
        x[i, 0] = bound
        if x.shape[1] > 1:
            rate = rate_r * n_r[i]
            for j in range(x.shape[1]):
                rate += rate_x[j] * x[i, j]
            if sign * rate > 0.0:
                x[i, 1] -= rate / rate_x[1]


_THRUST, _RPM = np.frompyfunc(thrust_of, 3, 1), np.frompyfunc(rpm_of, 3, 1)   # element-wise, any shape


class PropellerCharacteristic:
    """C(n) = k_fwd n|n| for n >= 0, k_rev n|n| for n < 0 (eqs 14, 16), and its exact inverse."""

    def __init__(self, k_fwd, k_rev):
        if k_fwd <= 0.0 or k_rev <= 0.0:
            raise ValueError(f"k_fwd and k_rev must be positive, got {k_fwd}, {k_rev}")
        self.k_fwd = float(k_fwd)
        self.k_rev = float(k_rev)

    def thrust(self, n):
        """f = C(n) [N] for n [rpm] of any shape; continuous and strictly increasing."""
        return np.asarray(_THRUST(np.asarray(n, dtype=float), self.k_fwd, self.k_rev), dtype=float)

    def rpm(self, f):
        """n = C^-1(f) [rpm] for f [N] of any shape (no division by a vanishing quantity at f = 0)."""
        return np.asarray(_RPM(np.asarray(f, dtype=float), self.k_fwd, self.k_rev), dtype=float)

    def limits(self, n_max_fwd, n_max_rev):
        """(forward, reverse) thrust limits [N]: C(n_max_fwd) and |C(-n_max_rev)| at the rpm limits."""
        return float(self.thrust(n_max_fwd)), float(-self.thrust(-n_max_rev))


class DriverModel:
    """Linear driver n = G(s) n_r with unit DC gain, as x' = A x + b n_r, n = c^T x (33)-(34).

    Observable canonical (companion) form of G = N(s)/D(s), D = s^m + a_{m-1} s^{m-1} + ... + a_0:
    A has -a_{m-1}, ..., -a_0 in its first column and ones on the superdiagonal, b = [b_{m-1}, ..., b_0],
    c = e_1, so that x_1 = n. order 1: G = 1/(tau s + 1); order 2: G = wn^2/(s^2 + 2 zeta wn s + wn^2).
    """

    def __init__(self, order, tau=None, wn=None, zeta=None):
        if order == 1:
            if tau is None or tau <= 0.0:
                raise ValueError(f"order 1 needs tau > 0, got {tau}")
            a, num = [1.0 / tau], [1.0 / tau]
        elif order == 2:
            if wn is None or zeta is None or wn <= 0.0 or zeta <= 0.0:
                raise ValueError(f"order 2 needs wn > 0 and zeta > 0, got wn={wn}, zeta={zeta}")
            a, num = [2.0 * zeta * wn, wn * wn], [0.0, wn * wn]
        else:
            raise ValueError(f"driver order must be 1 or 2, got {order}")
        self.order = order
        self.tau, self.wn, self.zeta = tau, wn, zeta
        self.A = np.zeros((order, order))
        self.A[:, 0] = -np.asarray(a)
        self.A[:-1, 1:] = np.eye(order - 1)
        self.b = np.asarray(num, dtype=float)
        self.c = np.eye(order)[0]
        self.rate_x = self.c @ self.A           # n' = rate_x . x + rate_r n_r (for driver_step_limited)
        self.rate_r = float(self.c @ self.b)
        self._zoh = {}

    @property
    def mean_delay(self):
        """T_d = -G'(0) = c^T A^-2 b, the centroid of the impulse response (tau, or 2 zeta/wn)."""
        return float(self.c @ np.linalg.solve(self.A, np.linalg.solve(self.A, self.b)))

    def discretise(self, h):
        """Exact zero-order-hold model x[k+1] = Phi x[k] + Gamma n_r[k].

        Phi = e^{A h} and Gamma = int_0^h e^{A s} ds b, both from one exponential of the augmented matrix
        [[A, b], [0, 0]] h (fmus/common/matrix_exp.py, numpy alone); cached per step size.
        """
        h = float(h)
        if h not in self._zoh:
            if h <= 0.0:
                raise ValueError(f"step size must be positive, got {h}")
            m = self.order
            aug = np.zeros((m + 1, m + 1))
            aug[:m, :m] = self.A * h
            aug[:m, m] = self.b * h
            E = expm(aug)
            if len(self._zoh) >= 16:
                self._zoh.clear()
            self._zoh[h] = (E[:m, :m].copy(), E[:m, m].copy())
        return self._zoh[h]


@dataclass(frozen=True)
class ThrusterData:
    """The contents of the thruster data file, as arrays and model objects."""

    positions: np.ndarray          # (n, 3) m, FRD, about O'
    directions: np.ndarray         # (n, 3) thrust direction for a positive command
    T_matrix: np.ndarray           # (6, n) published configuration matrix (4 digits), for checks only
    characteristic: PropellerCharacteristic
    max_rpm_fwd: float
    max_rpm_rev: float             # magnitude of the reverse limit
    table_rpm_thrust: np.ndarray   # (k, 2) [T200] rpm and thrust, for checks only
    tau: float                     # first-order fit [s]
    wn: float                      # second-order fit [rad/s]
    zeta: float
    default_order: int

    @property
    def B(self):
        """Configuration matrix built from the geometry (13)."""
        return configuration_matrix(self.positions, self.directions)

    @property
    def thrust_limits(self):
        """(forward, reverse) thrust limits [N] of every thruster, C(n) at the rpm limits (16)."""
        return self.characteristic.limits(self.max_rpm_fwd, self.max_rpm_rev)

    def capacity_per_dof(self):
        """c_k (6,) N, N m: the largest |F_k| in DOF k alone that the allocation F_t -> f = B^+ F_t (13) meets
        with every thruster within the smaller (reverse) of its thrust limits, C(n) at the rpm limits:
        c_k = f_lim / max_i |B^+_ik|. Then every thruster's load |f_i| / f_lim <= sum_k |F_k| / c_k for any F_t."""
        return min(self.thrust_limits) / np.abs(right_pseudo_inverse(self.B)).max(axis=0)

    def driver(self, order=None):
        """DriverModel of the given order (default: the data file's default_order)."""
        order = self.default_order if order is None else order
        return DriverModel(order, tau=self.tau, wn=self.wn, zeta=self.zeta)


def load_thruster_data(path=None):
    """Read the thruster data file (default: bluerov2_heavy_thrusters.yaml beside this module)."""
    raw = load_plain(DATA_FILE if path is None else path)
    units = raw["units"]
    static = raw["static_characteristic"]
    dyn = raw["dynamics"]
    table = np.asarray(static["table_pwm_rpm_thrustN"], dtype=float)
    return ThrusterData(
        positions=np.array([u["r"] for u in units], dtype=float),
        directions=np.array([u["d"] for u in units], dtype=float),
        T_matrix=np.array(raw["T_matrix"], dtype=float),
        characteristic=PropellerCharacteristic(static["k_fwd"], static["k_rev"]),
        max_rpm_fwd=float(static["max_rpm_fwd"]),
        max_rpm_rev=float(static["max_rpm_rev"]),
        table_rpm_thrust=table[:, 1:],
        tau=float(dyn["first_order_tau"]),
        wn=float(dyn["second_order"]["wn"]),
        zeta=float(dyn["second_order"]["zeta"]),
        default_order=int(dyn["default_order"]),
    )
