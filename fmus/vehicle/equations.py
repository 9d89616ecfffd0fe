"""The equations of the vehicle model, eqs (1)-(12), one function per matrix or vector of the paper:

    M nu_dot = -C(nu) nu - D(|nu|) nu - F_b(eta) + F_c + F_t      (1, restoring term on the physical side)
    eta_dot  = J(eta) nu                                            (2)

with M_b (6), C_b (8), C_a (9), D_q (11), F_b (12), the RK4 step of eqs (1)-(2) and their forms in a sea
current (nu_r = nu - nu_c, current.py). Body frame at O' (FRD), earth frame NED, eta = [x y z phi theta psi],
nu = [u v w p q r]; M_a, D_l, D_q are positive matrices (docs/vehicle.md gives every sign choice). The
kernels are `@kernel`s (fmus/common/jit.py): compiled by numba, or run as numpy code without it.
"""
import numpy as np

from ..common.jit import kernel
from ..common.kinematics import attitude_trig, eta_dot, eta_dot_into, skew
from ..common.linalg import matvec, matvec_into
from .current import current_kernel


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
    """The (i, k, j) of the non-zero entries of eq (11)'s D_q (6, 6, 6), in ascending order, shape (n, 3):
    the terms of D_q_terms_into (a vehicle's quadratic damping is mostly diagonal: the default's are 6 of
    216)."""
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
    """D_q_into (eq 11) over the non-zero entries of D_q only (terms = quadratic_terms(D_q)). The same
    value bit for bit at a finite nu: each entry of out takes the same products in the same order of k,
    less the exact zeros, and x + 0 is x."""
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
    """[eta; nu] of eqs (1)-(2) after h, as a new array (rk4_into)."""
    out = np.empty(12)
    parts = body_parts(body)
    rk4_into(x, force, h, n_substeps, parts, work_parts(workspace()), quadratic_terms(parts[8]), out)
    return out


@kernel
def rk4_into(x, force, h, n_substeps, parts, views, terms, out):
    """[eta; nu] of eqs (1)-(2) after h into out (12,): n_substeps classic RK4 steps of x_dot, force held
    (parts, views, terms: as nu_dot_into; out may not be x)."""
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
    """d/dt [eta; nu] of eqs (2) and (1) in a current: eta_dot = J(eta) nu is the motion over ground."""
    eta, nu = x[:6], x[6:]
    return np.concatenate((eta_dot(eta, nu), nu_dot_current(eta, nu, force, parts, v_c, v_c_dot, s)))


@kernel
def rk4_current(x, force, h, n_substeps, parts, v_c, v_c_dot):
    """The RK4 sub-steps of rk4 (eqs 1-2) in a current; each stage sees the current at its own time s
    (parts: as nu_dot_current)."""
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
    """advance_into in the current v_c + s v_c_dot (eqs 1-2): rk4_current and nu_dot_current at s = h."""
    parts = body_parts(body)
    x = rk4_current(x, force, h, n_substeps, parts, v_c, v_c_dot)
    return x, nu_dot_current(x[:6], x[6:], force, parts, v_c, v_c_dot, float(h))
