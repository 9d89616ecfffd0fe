"""Sea current: the relative velocity it gives the vehicle, and its Gauss-Markov part (docs/vehicle.md).

The current is uniform and given in the earth frame (NED), v_c = [V_N V_E V_D]; it enters the vehicle
through the relative velocity nu_r = nu - nu_c of Fossen (2011, ch. 10):

    nu_c = [R(Theta)^T v_c; 0 0 0],   nu_c_dot = [R^T v_c x omega + R^T v_c_dot; 0 0 0]   (omega = [p q r])

(d/dt R^T = -S(omega) R^T, so d/dt (R^T v_c) = -omega x R^T v_c + R^T v_c_dot, exactly).
"""
import math
import operator

import numpy as np

from ..common.jit import kernel
from ..common.kinematics import R_rows


def relative_velocity(eta, nu, v_c, v_c_dot, s=0.0):
    """(nu_r, nu_c_dot) of `current_kernel` for any sequences of floats (converted to arrays)."""
    as_array = lambda a: np.asarray(a, dtype=float)                  # noqa: E731
    return current_kernel(as_array(eta), as_array(nu), as_array(v_c), as_array(v_c_dot), float(s))


@kernel
def current_kernel(eta, nu, v_c, v_c_dot, s):
    """(nu_r, nu_c_dot): nu_r = nu - nu_c and nu_c_dot above, for the NED current v_c + s v_c_dot (m/s).

    v_c and v_c_dot are arrays of 3 floats, the current at the start of the step and its constant
    rate; s is the time since the start of the step. Scalar math (R's rows of kinematics), because this
    runs at every RK4 stage.
    """
    (r11, r12, r13), (r21, r22, r23), (r31, r32, r33) = R_rows(eta[3], eta[4], eta[5])
    a_N, a_E, a_D = v_c_dot[0], v_c_dot[1], v_c_dot[2]
    N, E, D = v_c[0] + s * a_N, v_c[1] + s * a_E, v_c[2] + s * a_D
    uc = r11 * N + r21 * E + r31 * D          # [uc vc wc] = R^T v_c, the current in the body frame
    vc = r12 * N + r22 * E + r32 * D
    wc = r13 * N + r23 * E + r33 * D
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    nu_r = np.array((u - uc, v - vc, w - wc, p, q, r))
    nu_c_dot = np.array((vc * r - wc * q + r11 * a_N + r21 * a_E + r31 * a_D,
                         wc * p - uc * r + r12 * a_N + r22 * a_E + r32 * a_D,
                         uc * q - vc * p + r13 * a_N + r23 * a_E + r33 * a_D,
                         0.0, 0.0, 0.0))
    return nu_r, nu_c_dot


class GaussMarkovCurrent:
    """The first-order Gauss-Markov part of the current, one process per NED component:

        v_gm_dot = -v_gm / T + w,   w white with intensity 2 sigma^2 / T,

    so that sigma is the stationary standard deviation and exp(-|lag| / T) the autocorrelation. It is
    advanced by the exact discretisation (an AR(1) process, exact for any step h)

        v_{k+1} = a v_k + sigma sqrt(1 - a^2) n_k,   a = exp(-h / T),   n_k ~ N(0, I_3),

    and v_0 is drawn from the stationary law N(0, sigma^2 I_3): the process is stationary from t = 0.
    The generator is numpy's default (PCG64) seeded with `seed`; one 3-vector n_k is drawn per step.
    """

    def __init__(self, T, sigma, seed):
        T, sigma = float(T), float(sigma)
        if not (math.isfinite(T) and T > 0.0):
            raise ValueError(f"the Gauss-Markov time constant must be finite and > 0 s, got {T}")
        if not (math.isfinite(sigma) and sigma >= 0.0):
            raise ValueError(f"the Gauss-Markov standard deviation must be finite and >= 0 m/s, got {sigma}")
        seed = operator.index(seed)
        if seed < 0:
            raise ValueError(f"the Gauss-Markov seed must be >= 0, got {seed}")
        self.T, self.sigma = T, sigma
        self._rng = np.random.default_rng(seed)
        self.value = sigma * self._rng.standard_normal(3)

    def advance(self, h):
        """v_{k+1} from v_k over a step of h seconds (the AR(1) recursion above); returns and keeps it.

        sqrt(1 - a^2) is computed as sqrt(-expm1(-2 h / T)), accurate also for h << T.
        """
        a = math.exp(-h / self.T)
        gain = self.sigma * math.sqrt(-math.expm1(-2.0 * h / self.T))
        self.value = a * self.value + gain * self._rng.standard_normal(3)
        return self.value
