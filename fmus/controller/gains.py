"""Default gains of both controllers and the checks that turn user values into arrays.

The defaults are sized for a BlueROV2-class vehicle (mass ~15 kg plus 6-19 kg added mass, inertia
~0.3-0.5 kg m^2, 8 thrusters of 40-50 N) and tuned on the full co-simulated mission (reference,
controller, observer, thrusters, vehicle); docs/controller.md gives the reasoning and the sweeps.
"""
import numpy as np

N_LAWS = 16

DEFAULT_K_P = (1.0, 1.0, 1.0, 1.0, 1.0, 1.0)            # 1/s, eq (20)
DEFAULT_K_V = (60.0, 60.0, 60.0, 5.0, 5.0, 5.0)         # N s/m and N m s/rad, eq (24)
# Gamma_1..16 of eqs (26)-(31), in the order of eq (24): C_0i (6), D_l, D_0i (6), F_b1, F_b2, d. Each is
# diagonal: the moment rows (4-6) get 1/5 of the force rows, as the inertia is ~40 times smaller than the
# mass. Scaled on the full mission: x5 of the first sizing; x15 saturates briefly, x30 diverges.
_ROWS = np.array([1.0, 1.0, 1.0, 0.2, 0.2, 0.2])
DEFAULT_GAMMAS = tuple(g * _ROWS for g in (1000.0,) * 6 + (2500.0,) + (5000.0,) * 6 + (2500.0, 2500.0, 10000.0))
# PID only, tuned on the 1 kg mission with the K_p, K_v above (scripts/tune_pid.py, docs/controller.md):
# the position rows minimise the RMS tracking error, the angular rows the worst pitch error.
DEFAULT_K_I = (100.0, 100.0, 100.0, 40.0, 40.0, 40.0)    # N/(m s) and N m/(rad s)
DEFAULT_INTEGRAL_LIMIT = 20.0                             # m s and rad s, anti-windup clamp (not reached)


def gain_matrix(value, name):
    """A symmetric positive semi-definite 6 x 6 gain from a scalar, a diagonal (6,) or a (6, 6) matrix."""
    arr = np.array(value, dtype=float)
    if arr.ndim == 0:
        arr = arr * np.eye(6)
    elif arr.shape == (6,):
        arr = np.diag(arr)
    if arr.shape != (6, 6):
        raise ValueError(f"{name} must be a scalar, a (6,) diagonal or a (6, 6) matrix, got shape {arr.shape}")
    if not np.allclose(arr, arr.T, rtol=0.0, atol=1e-12 * max(1.0, np.abs(arr).max())):
        raise ValueError(f"{name} must be symmetric")
    if np.linalg.eigvalsh(arr).min() < -1e-12 * max(1.0, np.abs(arr).max()):
        raise ValueError(f"{name} must be positive semi-definite")
    return arr


def law_gains(gammas):
    """Gamma_1..16 as a (16, 6) array of row gains: Gamma_i diagonal scales row k of dQdot/dU_i.

    `gammas` is one scalar for all laws, or 16 items each a scalar, a (6,) diagonal or a diagonal
    (6, 6) matrix. Zero freezes a law; negative gains are refused (they would make Q grow).
    """
    if np.ndim(gammas) == 0:
        rows = np.full((N_LAWS, 6), float(gammas))
    else:
        if len(gammas) != N_LAWS:
            raise ValueError(f"gammas needs {N_LAWS} entries (Gamma_1..Gamma_16), got {len(gammas)}")
        rows = np.empty((N_LAWS, 6))
        for i, g in enumerate(gammas):
            g = np.asarray(g, dtype=float)
            if g.shape == (6, 6):
                if np.count_nonzero(g - np.diag(np.diag(g))):
                    raise ValueError(f"Gamma_{i + 1} must be diagonal")
                g = np.diag(g)
            if g.shape not in ((), (6,)):
                raise ValueError(f"Gamma_{i + 1} must be a scalar, a (6,) or a diagonal (6, 6), got {g.shape}")
            rows[i] = g
    if (rows < 0.0).any():
        raise ValueError("the adaptation gains Gamma_i must be >= 0")
    return rows


def integral_bounds(value):
    """The PID anti-windup clamp as a (6,) array of positive bounds (np.inf disables it)."""
    arr = np.broadcast_to(np.asarray(value, dtype=float), (6,)).copy()
    if (arr <= 0.0).any():
        raise ValueError("integral_limit must be > 0 (use inf for no clamp)")
    return arr
