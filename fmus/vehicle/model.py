"""6-DOF vehicle model of eqs (1)-(12) with a payload that can change during the run.

    M nu_dot = -C(nu) nu - D(|nu|) nu - F_b(eta) + F_c + F_t      (1, restoring term on the physical side)
    eta_dot  = J(eta) nu                                            (2)

Body frame at O' (FRD), earth frame NED, eta = [x y z phi theta psi], nu = [u v w p q r]. Added mass and
damping are positive matrices here (M_a = -diag(X_udot, ...)); see docs/vehicle.md for every sign choice.
The payload mass is an input: changing it changes m, r_G, I_O, W and the buoyancy (docs/vehicle.md, "Payload").
In a sea current (NED) the added-mass and damping terms act on nu_r = nu - nu_c (current.py, nu_dot_current).
The equation functions and the RK4 step are `@kernel`s (fmus/common/jit.py): compiled by numba, or run
as numpy code without it; VehicleModel keeps the state, the mass properties and the checks.
"""
import math
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np

from ..common.data_files import own_file
from ..common.jit import kernel
from ..common.kinematics import attitude_trig, eta_dot, eta_dot_into, skew
from ..common.linalg import matvec, matvec_into
from .current import current_kernel

# the unit's own data files (their JSON twins inside an FMU: fmus/common/data_files.py)
DEFAULT_DATA = own_file(Path(__file__).parent / "bluerov2_heavy.yaml")
NO_ARM_DATA = own_file(Path(__file__).parent / "bluerov2_heavy_no_arm.yaml")

ADDED_MASS_NAMES = ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot")
LINEAR_DAMPING_NAMES = ("X_u", "Y_v", "Z_w", "K_p", "M_q", "N_r")
QUADRATIC_DAMPING_NAMES = ("X_uu", "Y_vv", "Z_ww", "K_pp", "M_qq", "N_rr")


class VehicleStateError(ArithmeticError):
    """The integrated state left the model's domain (non-finite, or theta at the Euler-angle singularity)."""


# --- eqs (6)-(12) -------------------------------------------------------------------------------------

def inertia_matrix(Ix, Iy, Iz, Ixy=0.0, Ixz=0.0, Iyz=0.0):
    """I_O of eq (6) from moments and products of inertia (I_xy = integral of x y dm): products enter with -."""
    return np.array([[Ix, -Ixy, -Ixz],
                     [-Ixy, Iy, -Iyz],
                     [-Ixz, -Iyz, Iz]], dtype=float)


def M_b(m, r_G, I_O):
    """Rigid-body inertia matrix about O', eq (6): [[m I, -m S(r_G)], [m S(r_G), I_O]]."""
    S = m * skew(r_G)
    out = np.zeros((6, 6))
    out[:3, :3] = m * np.eye(3)
    out[:3, 3:] = -S
    out[3:, :3] = S
    out[3:, 3:] = I_O
    return out


@kernel
def C_b(nu, m, r_G, I_O):
    """Rigid-body Coriolis-centripetal matrix about O', eq (8), as a new matrix (C_b_into)."""
    out = np.empty((6, 6))
    C_b_into(nu, m, r_G, I_O, out)
    return out


@kernel
def C_b_into(nu, m, r_G, I_O, out):
    """Rigid-body Coriolis-centripetal matrix about O', eq (8), in the form of Fossen (1994, eq 2.102),
    into out (6, 6).

    C12 = -m S(nu1) - m S(nu2) S(r_G), C21 = -C12^T, C22 = -S(I_O nu2), upper-left block zero; it is
    skew-symmetric, so nu^T C_b(nu) nu = 0. Written entry by entry (S(w) S(r) = r w^T - (w . r) I) because
    this runs four times per RK4 sub-step.
    """
    u, v, w, p, q, r = nu[0], nu[1], nu[2], nu[3], nu[4], nu[5]
    x, y, z = r_G[0], r_G[1], r_G[2]
    a = I_O[0, 0] * p + I_O[0, 1] * q + I_O[0, 2] * r          # I_O nu2
    b = I_O[1, 0] * p + I_O[1, 1] * q + I_O[1, 2] * r
    c = I_O[2, 0] * p + I_O[2, 1] * q + I_O[2, 2] * r
    d = x * p + y * q + z * r
    out[:, :] = 0.0
    out[0, 3], out[0, 4], out[0, 5] = m * (d - x * p), m * (w - x * q), -m * (v + x * r)
    out[1, 3], out[1, 4], out[1, 5] = -m * (w + y * p), m * (d - y * q), m * (u - y * r)
    out[2, 3], out[2, 4], out[2, 5] = m * (v - z * p), -m * (u + z * q), m * (d - z * r)
    for i in range(3):
        for j in range(3):
            out[3 + j, i] = -out[i, 3 + j]
    out[3, 4], out[3, 5] = c, -b
    out[4, 3], out[4, 5] = -c, a
    out[5, 3], out[5, 4] = b, -a


@kernel
def C_a(nu, M_a):
    """Added-mass Coriolis-centripetal matrix, eq (9), as a new matrix (C_a_into)."""
    out = np.empty((6, 6))
    C_a_into(nu, M_a, np.empty(6), out)
    return out


@kernel
def C_a_into(nu, M_a, c_a, out):
    """Added-mass Coriolis-centripetal matrix, eq (9), with c_a = M_a nu for a positive M_a, into out
    (6, 6) (c_a (6,): scratch for M_a nu).

    C_a = [[0, -S(c_a1)], [-S(c_a1), -S(c_a2)]]: the pattern of eq (9) (Fossen 1994, eq 2.107, written for
    negative derivatives) with c_a replaced by -c_a, so that C_a(nu) nu = [w x c_a1; v x c_a1 + w x c_a2]
    (Kirchhoff). Skew-symmetric.
    """
    matvec_into(M_a, nu, c_a)
    a1, a2, a3, a4, a5, a6 = c_a[0], c_a[1], c_a[2], c_a[3], c_a[4], c_a[5]
    out[:, :] = 0.0
    out[0, 4], out[0, 5], out[1, 3], out[1, 5], out[2, 3], out[2, 4] = a3, -a2, -a3, a1, a2, -a1
    out[3, 1], out[3, 2], out[4, 0], out[4, 2], out[5, 0], out[5, 1] = a3, -a2, -a3, a1, a2, -a1
    out[3, 4], out[3, 5], out[4, 3], out[4, 5], out[5, 3], out[5, 4] = a6, -a5, -a6, a4, a5, -a4


@kernel
def D_q(nu_abs, D_q):
    """Quadratic damping matrix of eq (11) at |nu| = nu_abs, as a new matrix (D_q_into)."""
    out = np.empty((6, 6))
    D_q_into(nu_abs, D_q, out)
    return out


@kernel
def D_q_into(nu, D_q, out):
    """Quadratic damping matrix of eq (11) into out (6, 6): row i is |nu|^T D_q[i], D_q of shape (6, 6, 6)."""
    out[:, :] = 0.0
    for i in range(6):
        for k in range(6):
            nu_abs = abs(nu[k])
            if nu_abs != 0.0:
                for j in range(6):
                    out[i, j] += nu_abs * D_q[i, k, j]


@kernel
def quadratic_terms(D_q):
    """The (i, k, j) of the non-zero entries of D_q (6, 6, 6), in ascending order, shape (n, 3): the terms
    of D_q_terms_into (a vehicle's quadratic damping is mostly diagonal: the default's are 6 of 216)."""
    n = 0
    for i in range(6):
        for k in range(6):
            for j in range(6):
                if D_q[i, k, j] != 0.0:
                    n += 1
    terms = np.empty((n, 3), dtype=np.int64)
    n = 0
    for i in range(6):
        for k in range(6):
            for j in range(6):
                if D_q[i, k, j] != 0.0:
                    terms[n, 0], terms[n, 1], terms[n, 2] = i, k, j
                    n += 1
    return terms


@kernel
def D_q_terms_into(nu, D_q, terms, out):
    """D_q_into over the non-zero entries of D_q only (terms = quadratic_terms(D_q)). The same value bit
    for bit at a finite nu: each entry of out takes the same products in the same order of k, less the
    exact zeros, and x + 0 is x."""
    out[:, :] = 0.0
    for n in range(terms.shape[0]):
        i, k, j = terms[n, 0], terms[n, 1], terms[n, 2]
        nu_abs = abs(nu[k])
        if nu_abs != 0.0:
            out[i, j] += nu_abs * D_q[i, k, j]


@kernel
def F_b(eta, W, W_w, r_G, r_B):
    """Restoring vector of eq (12) (Fossen's g(eta)); W weight, W_w buoyancy, B = centre of buoyancy.

    It enters eq (1) with a minus sign: a vehicle with W > W_w sinks (+z), G below B rights it.
    """
    out = np.empty(6)
    F_b_into(attitude_trig(eta), W, W_w, r_G, r_B, out)
    return out


@kernel
def F_b_into(trig, W, W_w, r_G, r_B, out):
    """F_b of eq (12) into out (6,), from trig = attitude_trig(eta)."""
    cphi, sphi, cth, sth = trig[0], trig[1], trig[2], trig[3]
    dW = W - W_w
    mx = W * r_G[0] - W_w * r_B[0]
    my = W * r_G[1] - W_w * r_B[1]
    mz = W * r_G[2] - W_w * r_B[2]
    out[0] = dW * sth
    out[1] = -dW * cth * sphi
    out[2] = -dW * cth * cphi
    out[3] = -my * cth * cphi + mz * cth * sphi
    out[4] = mz * sth + mx * cth * cphi
    out[5] = -my * sth - mx * cth * sphi


# The kernels take the vehicle's data and their scratch as one float64 array each (a compiled call pays
# for every array it is given: packed, a step's call costs about 1 us less).
WORK_SIZE = 2 * 36 + 3 * 6 + 4 * 12 + 12


def pack_body(m, r_G, I_O, W, W_w, r_B, M_a, D_l, D_q, M_inv):
    """The body array of the kernels: [m, W, W_w, r_G, r_B, I_O, M_a, D_l, D_q, M^-1] flattened (body_parts)."""
    return np.concatenate([np.ravel(np.asarray(a, dtype=float)) for a in (m, W, W_w, r_G, r_B, I_O, M_a, D_l,
                                                                           D_q, M_inv)])


@kernel
def body_parts(body):
    """(m, r_G, I_O, W, W_w, r_B, M_a, D_l, D_q, M^-1) of a pack_body array, the arrays as views of it."""
    return (body[0], body[3:6], body[9:18].reshape((3, 3)), body[1], body[2], body[6:9],
            body[18:54].reshape((6, 6)), body[54:90].reshape((6, 6)), body[90:306].reshape((6, 6, 6)),
            body[306:342].reshape((6, 6)))


@kernel
def workspace():
    """The scratch array of the still-water kernels (nu_dot_into, rk4_into): see work_parts."""
    return np.zeros(WORK_SIZE)


@kernel
def work_parts(work):
    """(two (6, 6) matrices, three (6,) vectors, the four RK4 stages (4, 12), a stage's state (12,)) as
    views of a workspace() array."""
    return (work[0:72].reshape((2, 6, 6)), work[72:90].reshape((3, 6)), work[90:138].reshape((4, 12)),
            work[138:150])


@kernel
def nu_dot(eta, nu, force, body):
    """nu_dot from eq (1) in still water, as a new array (nu_dot_into)."""
    out = np.empty(6)
    parts = body_parts(body)
    nu_dot_into(attitude_trig(eta), nu, force, parts, work_parts(workspace()), quadratic_terms(parts[8]), out)
    return out


@kernel
def nu_dot_into(trig, nu, force, parts, views, terms, out):
    """nu_dot from eq (1) in still water: M^-1 (force - [C_b + C_a + D_l + D_q(|nu|)] nu - F_b(eta)), into
    out (6,), from trig = attitude_trig(eta).

    parts: body_parts of the vehicle's body array (VehicleModel.body); views: work_parts of a workspace()
    (the callers unpack both once per step: unpacked at every stage they cost about 3 us a step);
    terms: quadratic_terms of the body's D_q.
    """
    m, r_G, I_O, W, W_w, r_B, M_a, D_l, D_qm, M_inv = parts
    matrices, vectors = views[0], views[1]
    C_D, matrix = matrices[0], matrices[1]
    C_b_into(nu, m, r_G, I_O, C_D)                       # C_D = C_b + C_a + D_l + D_q(|nu|), term by term
    C_a_into(nu, M_a, vectors[0], matrix)
    C_D += matrix
    C_D += D_l
    D_q_terms_into(nu, D_qm, terms, matrix)
    C_D += matrix
    damping, restoring, net = vectors[0], vectors[1], vectors[2]
    matvec_into(C_D, nu, damping)
    F_b_into(trig, W, W_w, r_G, r_B, restoring)
    for i in range(6):
        net[i] = force[i] - damping[i] - restoring[i]
    matvec_into(M_inv, net, out)


@kernel
def x_dot_into(x, force, parts, views, terms, out):
    """d/dt [eta; nu] of eqs (2) and (1) in still water, into out (12,) (parts, views, terms: as
    nu_dot_into)."""
    trig = attitude_trig(x)
    eta_dot_into(trig, x[6:], out[:6])
    nu_dot_into(trig, x[6:], force, parts, views, terms, out[6:])


@kernel
def x_dot(x, force, body):
    """d/dt [eta; nu] of eqs (2) and (1) in still water, as a new array (x_dot_into)."""
    out = np.empty(12)
    parts = body_parts(body)
    x_dot_into(x, force, parts, work_parts(workspace()), quadratic_terms(parts[8]), out)
    return out


@kernel
def rk4(x, force, h, n_substeps, body):
    """[eta; nu] after h, as a new array (rk4_into)."""
    out = np.empty(12)
    parts = body_parts(body)
    rk4_into(x, force, h, n_substeps, parts, work_parts(workspace()), quadratic_terms(parts[8]), out)
    return out


@kernel
def rk4_into(x, force, h, n_substeps, parts, views, terms, out):
    """[eta; nu] after h into out (12,): n_substeps classic RK4 steps of x_dot, force held (parts, views,
    terms: as nu_dot_into; out may not be x)."""
    k, stage = views[2], views[3]
    dt = h / n_substeps
    out[:] = x
    for _ in range(n_substeps):
        x_dot_into(out, force, parts, views, terms, k[0])
        for i in range(12):
            stage[i] = out[i] + 0.5 * dt * k[0, i]
        x_dot_into(stage, force, parts, views, terms, k[1])
        for i in range(12):
            stage[i] = out[i] + 0.5 * dt * k[1, i]
        x_dot_into(stage, force, parts, views, terms, k[2])
        for i in range(12):
            stage[i] = out[i] + dt * k[2, i]
        x_dot_into(stage, force, parts, views, terms, k[3])
        for i in range(12):
            out[i] = out[i] + dt / 6.0 * (k[0, i] + 2.0 * (k[1, i] + k[2, i]) + k[3, i])


@kernel
def nu_dot_current(eta, nu, force, parts, v_c, v_c_dot, s):
    """nu_dot in the NED current v_c + s v_c_dot, from Fossen's (2011) eq (10.1) with the terms of eq (1),

        M_b nu_dot + C_b(nu) nu + M_a nu_r_dot + [C_a(nu_r) + D_l + D_q(|nu_r|)] nu_r + F_b(eta) = force

    and nu_r_dot = nu_dot - nu_c_dot (current.py), that is, with M = M_b + M_a,
        M nu_dot = force - C_b(nu) nu - [C_a(nu_r) + D_l + D_q(|nu_r|)] nu_r - F_b(eta) + M_a nu_c_dot.

    parts: body_parts of the vehicle's body array.
    """
    m, r_G, I_O, W, W_w, r_B, M_a, D_l, D_qm, M_inv = parts
    nu_r, nu_c_dot = current_kernel(eta, nu, v_c, v_c_dot, s)
    hydro = matvec(C_a(nu_r, M_a) + D_l + D_q(np.abs(nu_r), D_qm), nu_r)
    rigid = matvec(C_b(nu, m, r_G, I_O), nu)
    return matvec(M_inv, force - rigid - hydro - F_b(eta, W, W_w, r_G, r_B) + matvec(M_a, nu_c_dot))


@kernel
def x_dot_current(x, force, parts, v_c, v_c_dot, s):
    """d/dt [eta; nu] in a current: eta_dot = J(eta) nu is the motion over ground."""
    eta, nu = x[:6], x[6:]
    return np.concatenate((eta_dot(eta, nu), nu_dot_current(eta, nu, force, parts, v_c, v_c_dot, s)))


@kernel
def rk4_current(x, force, h, n_substeps, parts, v_c, v_c_dot):
    """The RK4 sub-steps of rk4 in a current; each stage sees the current at its own time s (parts: as
    nu_dot_current)."""
    dt = h / n_substeps
    for i in range(n_substeps):
        s = i * dt
        k1 = x_dot_current(x, force, parts, v_c, v_c_dot, s)
        k2 = x_dot_current(x + 0.5 * dt * k1, force, parts, v_c, v_c_dot, s + 0.5 * dt)
        k3 = x_dot_current(x + 0.5 * dt * k2, force, parts, v_c, v_c_dot, s + 0.5 * dt)
        k4 = x_dot_current(x + dt * k3, force, parts, v_c, v_c_dot, s + dt)
        x = x + dt / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
    return x


@kernel
def advance_into(x, force, h, n_substeps, body, work, terms, out):
    """[x after h by rk4; nu_dot there by eq (1)] into out (18,): a macro step and the acceleration it
    ends with, in one kernel call (the acceleration is an output of the unit and the arm's M_m nu_dot_k
    term); terms = quadratic_terms of the body's D_q, found once with the body (VehicleModel)."""
    parts, views = body_parts(body), work_parts(work)
    rk4_into(x, force, h, n_substeps, parts, views, terms, out[:12])
    nu_dot_into(attitude_trig(out), out[6:12], force, parts, views, terms, out[12:])


@kernel
def advance_current(x, force, h, n_substeps, body, v_c, v_c_dot):
    """advance in the current v_c + s v_c_dot: rk4_current and nu_dot_current at s = h."""
    parts = body_parts(body)
    x = rk4_current(x, force, h, n_substeps, parts, v_c, v_c_dot)
    return x, nu_dot_current(x[:6], x[6:], force, parts, v_c, v_c_dot, float(h))


# --- parameters and payload ---------------------------------------------------------------------------

@dataclass(frozen=True)
class VehicleParameters:
    """Vehicle data about O'. m and V are the vehicle's without payload; M_a, D_l, D_q are positive."""

    m: float            # kg, vehicle without payload
    r_G: np.ndarray     # (3,) m, centre of gravity
    r_B: np.ndarray     # (3,) m, centre of buoyancy
    I_O: np.ndarray     # (3, 3) kg m^2, inertia about O' (eq 6 layout)
    V: float            # m^3, displaced volume
    rho: float          # kg/m^3, water density
    g: float            # m/s^2
    M_a: np.ndarray     # (6, 6) added mass, eq (7)
    D_l: np.ndarray     # (6, 6) linear damping, eq (10)
    D_q: np.ndarray     # (6, 6, 6) quadratic damping, eq (11)
    r_p: np.ndarray     # (3,) m, payload grip point
    rho_p: float        # kg/m^3, payload density

    _SHAPES = {"r_G": (3,), "r_B": (3,), "I_O": (3, 3), "M_a": (6, 6), "D_l": (6, 6), "D_q": (6, 6, 6),
               "r_p": (3,)}

    def __post_init__(self):
        for f in fields(self):
            value = getattr(self, f.name)
            shape = self._SHAPES.get(f.name, ())
            arr = np.array(value, dtype=float)
            if arr.shape != shape:
                raise ValueError(f"VehicleParameters.{f.name} must have shape {shape}, got {arr.shape}")
            if not np.all(np.isfinite(arr)):
                raise ValueError(f"VehicleParameters.{f.name} must be finite, got {value}")
            object.__setattr__(self, f.name, arr if shape else float(arr))
        for name in ("m", "V", "rho", "rho_p"):
            if getattr(self, name) <= 0.0:
                raise ValueError(f"VehicleParameters.{name} must be positive, got {getattr(self, name)}")
        for name in ("I_O", "M_a"):
            mat = getattr(self, name)
            if not np.allclose(mat, mat.T, rtol=1e-9, atol=1e-12):
                raise ValueError(f"VehicleParameters.{name} must be symmetric (the kinetic energy is a "
                                 f"quadratic form), got\n{mat}")

    @classmethod
    def from_yaml(cls, path=None):
        """Load a data file in the layout of bluerov2_heavy.yaml (None: that default file)."""
        path = DEFAULT_DATA if path is None else Path(path)
        from . import parts as parts_module      # (parts.py imports this module for load_parameters)

        data, tree = parts_module.read_yaml(path)
        try:
            env, payload = data["environment"], data["payload"]
            if "parts" in data:                   # a vehicle built from parts (parts.py), lumped about O'
                if "rigid_body" in data:
                    raise parts_module.DataFileError("give `parts:` or `rigid_body:`, not both",
                                                     parts_module.where(path, tree, ("rigid_body",)))
                body = parts_module.lump(parts_module.parts_of(data, tree, path), float(env["rho"]),
                                         float(env["g"]))
                mass, r_G, r_B, I_O, V = body.m, body.r_G, body.r_B, body.I_O, body.V
            else:
                body = data["rigid_body"]
                mass, r_G, r_B, V = body["mass"], body["r_G"], body["r_B"], body["volume"]
                I_O = inertia_matrix(**body["inertia_O"])
            return cls(
                m=mass, r_G=r_G, r_B=r_B, I_O=I_O, V=V, rho=env["rho"], g=env["g"],
                M_a=_matrix_or_derivatives(data, "added_mass", ADDED_MASS_NAMES),
                D_l=_matrix_or_derivatives(data, "linear_damping", LINEAR_DAMPING_NAMES),
                D_q=_quadratic_damping(data, "quadratic_damping", QUADRATIC_DAMPING_NAMES),
                r_p=payload["grip_point"], rho_p=payload["density"],
            )
        except parts_module.DataFileError:
            raise
        except KeyError as err:
            raise ValueError(f"{path}: missing entry {err}; see the layout of {DEFAULT_DATA}") from None
        except (TypeError, ValueError) as err:
            raise ValueError(f"{path}: {err}") from None


def _derivatives(data, key, names):
    """The six named Fossen derivatives of section `key`, checking that nothing else is there."""
    if set(data[key]) != set(names):
        raise ValueError(f"'{key}' must hold exactly {list(names)}, or a single full-matrix entry; "
                         f"got {sorted(data[key])}")
    return np.array([data[key][n] for n in names], dtype=float)


def _matrix_or_derivatives(data, key, names):
    """A positive 6x6 matrix: given as {matrix: 6x6}, or as -diag of the six Fossen derivatives."""
    if list(data[key]) == ["matrix"]:
        return np.array(data[key]["matrix"], dtype=float)
    return np.diag(0.0 - _derivatives(data, key, names))   # 0.0 - x: no -0.0 in the interface


def _quadratic_damping(data, key, names):
    """D_q (6, 6, 6) of eq (11): {matrices: six 6x6}, or D_q[i][i, i] = -(i-th Fossen derivative)."""
    if list(data[key]) == ["matrices"]:
        return np.array(data[key]["matrices"], dtype=float)
    out = np.zeros((6, 6, 6))
    i = np.arange(6)
    out[i, i, i] = -_derivatives(data, key, names)
    return out


@dataclass(frozen=True)
class MassProperties:
    """Mass, weight and buoyancy of vehicle plus payload, all about O'."""

    m: float            # kg
    r_G: np.ndarray     # (3,) m
    I_O: np.ndarray     # (3, 3) kg m^2
    W: float            # N, total weight
    W_w: float          # N, total buoyancy
    r_B: np.ndarray     # (3,) m, centre of the displaced volume


def with_payload(params, dm):
    """Mass properties with a point payload dm held at r_p (docs/vehicle.md, "Payload").

    m' = m + dm, r_G' = (m r_G + dm r_p)/m', I_O' = I_O + dm (|r_p|^2 I - r_p r_p^T), W = m' g; the payload
    displaces dm/rho_p at r_p, so W_w = rho g (V + dm/rho_p) and r_B moves to the volume-weighted centre.
    """
    m = params.m + dm
    r_p = params.r_p
    dV = dm / params.rho_p
    V = params.V + dV
    return MassProperties(
        m=m,
        r_G=(params.m * params.r_G + dm * r_p) / m,
        I_O=params.I_O + dm * (r_p @ r_p * np.eye(3) - np.outer(r_p, r_p)),
        W=m * params.g,
        W_w=params.rho * params.g * V,
        r_B=(params.V * params.r_B + dV * r_p) / V,
    )


# --- the integrated model -----------------------------------------------------------------------------

def _current(v_c, v_c_dot):
    """(v_c, v_c_dot) as two arrays of 3 floats, or None when both are absent or zero (still water)."""
    if v_c is None and v_c_dot is None:
        return None
    v_c, v_c_dot = _ned(v_c), _ned(v_c_dot)
    if not (np.count_nonzero(v_c) or np.count_nonzero(v_c_dot)):      # (cheaper than .any() per step)
        return None
    if not math.isfinite(sum(v_c.tolist()) + sum(v_c_dot.tolist())):
        raise ValueError(f"the sea current must be finite, got v_c = {v_c.tolist()} m/s, "
                         f"v_c_dot = {v_c_dot.tolist()} m/s2")
    return v_c, v_c_dot


def _ned(a):
    """A NED vector of the current as an array of 3 floats (None: zero)."""
    if a is None:
        return np.zeros(3)
    a = np.array(a, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"the sea current and its rate must have 3 NED entries, got {a.tolist()}")
    return a


class VehicleModel:
    """State (eta, nu) of eqs (1)-(2), advanced by classic RK4 with the inputs held over a macro step."""

    def __init__(self, params, eta0=None, nu0=None, n_substeps=2, theta_max=np.radians(85.0)):
        if int(n_substeps) != n_substeps or n_substeps < 1:
            raise ValueError(f"n_substeps must be a positive integer, got {n_substeps}")
        if not 0.0 < theta_max < 0.5 * np.pi:
            raise ValueError(f"theta_max must lie in (0, 90) deg, got {np.degrees(theta_max)} deg")
        self.params = params
        self.n_substeps = int(n_substeps)
        self.theta_max = float(theta_max)
        eta = np.zeros(6) if eta0 is None else np.array(eta0, dtype=float)
        nu = np.zeros(6) if nu0 is None else np.array(nu0, dtype=float)
        if eta.shape != (6,) or nu.shape != (6,):
            raise ValueError(f"eta0 and nu0 must have 6 entries, got {eta.shape} and {nu.shape}")
        self._set(np.concatenate((eta, nu, np.zeros(6))))    # nu_dot zero before the first step
        self._zero6 = np.zeros(6)
        self._work = workspace()               # scratch of the still-water kernels
        self.M_m = np.zeros((6, 6))            # inertia of an attached arm reflected at O' (docs/manipulator.md)
        self.attached = False                  # whether M_m is not zero
        self._update_mass(0.0)
        self._check_state(self.state, None, None, None)

    def _set(self, result):
        """Take `result` = [eta; nu; nu_dot] (18,) as the model's: `state` ([eta; nu]) and `nu_dot` (the
        acceleration after the latest step) are views of it, so a unit outputs all three from one array."""
        self.result = result
        self.state = result[:12]
        self.nu_dot = result[12:]

    @property
    def eta(self):
        """[x y z phi theta psi] (a view of `state`)."""
        return self.state[:6]

    @eta.setter
    def eta(self, value):
        self._set(np.concatenate((np.asarray(value, dtype=float), self.state[6:], self.nu_dot)))

    @property
    def nu(self):
        """[u v w p q r] (a view of `state`)."""
        return self.state[6:]

    @nu.setter
    def nu(self, value):
        self._set(np.concatenate((self.state[:6], np.asarray(value, dtype=float), self.nu_dot)))

    def set_payload(self, mass):
        """Set the payload mass (kg) held at r_p; mass properties and M^-1 are recomputed only on a change."""
        mass = float(mass)
        if not math.isfinite(mass) or mass < 0.0:
            raise ValueError(f"payload mass must be finite and >= 0 kg, got {mass}")
        if mass != self.payload_mass:
            self._update_mass(mass)

    def set_attached_inertia(self, M_m):
        """Set M_m, the inertia of an attached arm reflected at O' (symmetric 6x6): the vehicle then
        integrates (M + M_m) nu_dot = ... + F_m + M_m nu_dot_k (docs/manipulator.md, eq M13), so that the
        arm's acceleration-dependent reaction -M_m nu_dot is implicit. Recomputed only on a change."""
        M_m = np.asarray(M_m, dtype=float)
        if M_m.shape != (6, 6) or not np.all(np.isfinite(M_m)):
            raise ValueError(f"the attached inertia M_m must be a finite 6x6 matrix, got {M_m.tolist()}")
        if not np.array_equal(M_m, M_m.T):
            raise ValueError(f"the attached inertia M_m must be symmetric, got\n{M_m}")
        if not np.array_equal(M_m, self.M_m):
            self.M_m = M_m.copy()
            self.attached = bool(np.count_nonzero(M_m))
            self._update_mass(self.payload_mass)

    def _update_mass(self, mass):
        props = with_payload(self.params, mass)
        M = M_b(props.m, props.r_G, props.I_O) + self.params.M_a
        if self.attached:
            M = M + self.M_m
        try:
            np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            raise ValueError(f"M = M_b + M_a (eq 3) + M_m (an attached arm's inertia) is not positive definite "
                             f"with a payload of {mass} kg:\n{M}") from None
        self.payload_mass = mass
        self.mass_properties = props
        self.M = M
        self._M_inv = np.linalg.inv(M)
        par = self.params
        self.body = pack_body(props.m, props.r_G, props.I_O, props.W, props.W_w, props.r_B, par.M_a, par.D_l,
                              par.D_q, self._M_inv)
        self._terms = quadratic_terms(par.D_q)   # D_q's non-zero entries, not searched at every step

    def kinetic_energy(self, nu):
        """0.5 nu^T M nu with the current M (eq 3)."""
        return 0.5 * nu @ self.M @ nu

    def derivatives(self, eta, nu, tau, F_c, v_c=None, v_c_dot=None):
        """(eta_dot, nu_dot) of eqs (2) and (1) for thrust tau = F_t and umbilical force F_c (body frame),
        in the NED sea current v_c (m/s) changing at the rate v_c_dot (m/s^2) (None: zero)."""
        eta, nu = np.asarray(eta, dtype=float), np.asarray(nu, dtype=float)
        force = np.asarray(tau, dtype=float) + F_c
        current = _current(v_c, v_c_dot)
        if current is None:
            return eta_dot(eta, nu), nu_dot(eta, nu, force, self.body)
        return eta_dot(eta, nu), nu_dot_current(eta, nu, force, body_parts(self.body), *current, 0.0)

    def step(self, h, tau, F_c=None, t=None, v_c=None, v_c_dot=None, F_m=None):
        """Advance by h with tau, F_c and F_m held constant: n_substeps classic RK4 steps of h / n_substeps.

        F_m is the wrench of an attached arm at O' (None: none); with an attached inertia M_m
        (set_attached_inertia) the force is F_t + F_c + F_m + M_m nu_dot_k (eq M13), nu_dot_k the
        acceleration after the previous step, the one the arm's wrench was computed with.

        v_c is the sea current (NED, m/s) at the start of the step and v_c_dot (m/s^2) its constant rate
        over the step, so the current at time s into the step is v_c + s v_c_dot (None: zero). Without a
        current (both absent or zero) the still-water expressions of eq (1) are evaluated unchanged.
        t (the time at the start of the step) only labels error messages. On a VehicleStateError the
        state is left at its value before the step.
        """
        force = np.asarray(tau, dtype=float) + (self._zero6 if F_c is None else F_c)
        if F_m is not None:
            force = force + F_m
        if self.attached:
            force = force + self.M_m @ self.nu_dot
        current = _current(v_c, v_c_dot)
        out = np.empty(18)
        if current is None:
            advance_into(self.state, force, h, self.n_substeps, self.body, self._work, self._terms, out)
        else:
            out[:12], out[12:] = advance_current(self.state, force, h, self.n_substeps, self.body, *current)
        self._check_state(out[:12], force, t, h)
        self._set(out)

    def _check_state(self, x, force, t, h):
        """Raise VehicleStateError if x = [eta; nu] is non-finite or |theta| >= theta_max (h None: the
        initial state)."""
        if math.isfinite(sum(x.tolist())) and abs(x[4]) < self.theta_max:
            return
        eta, nu, theta = x[:6], x[6:], x[4]
        when = "" if t is None else f"at t = {t:.6g} s, "
        if h is None:
            what, fix, kept = "in the initial state", "check eta0 and nu0", ""
        else:
            what, kept = f"after the step of h = {h} s", " The state was not updated."
            if not np.all(np.isfinite(force)):
                fix = f"the input F_t + F_c = {force} is not finite; check the thrust demand and the umbilical force"
            else:
                fix = ("the inputs were finite, so the integration diverged; reduce the macro step h, raise "
                       "n_substeps, or look for an unbounded thrust demand")
        if not (np.all(np.isfinite(eta)) and np.all(np.isfinite(nu))):
            raise VehicleStateError(f"{when}the vehicle state is non-finite {what} "
                                    f"(eta = {eta}, nu = {nu}): {fix}.{kept}")
        raise VehicleStateError(
            f"{when}theta = {np.degrees(theta):.1f} deg reached the Euler-angle singularity limit "
            f"theta_max = {np.degrees(self.theta_max):.1f} deg {what} (J(eta) of eq 2 is singular at "
            f"+-90 deg); reduce the pitch command or the pitch moment, or check that G lies below B in the "
            f"vehicle data.{kept}")
