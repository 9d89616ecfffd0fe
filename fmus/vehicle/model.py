"""6-DOF vehicle model of eqs (1)-(12) with a payload that can change during the run.

    M nu_dot = -C(nu) nu - D(|nu|) nu - F_b(eta) + F_c + F_t      (1, restoring term on the physical side)
    eta_dot  = J(eta) nu                                            (2)

Body frame at O' (FRD), earth frame NED, eta = [x y z phi theta psi], nu = [u v w p q r]. Added mass and
damping are positive matrices here (M_a = -diag(X_udot, ...)); see docs/vehicle.md for every sign choice.
The payload mass is an input: changing it changes m, r_G, I_O, W and the buoyancy (docs/vehicle.md, "Payload").
In a sea current (NED) the added-mass and damping terms act on nu_r = nu - nu_c (current.py, _nu_dot_current).
"""
import math
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
from ruamel.yaml import YAML

from ..common.kinematics import eta_dot, skew
from .current import relative_velocity

DEFAULT_DATA = Path(__file__).parent / "bluerov2_heavy.yaml"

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


def C_b(nu, m, r_G, I_O):
    """Rigid-body Coriolis-centripetal matrix about O', eq (8), in the form of Fossen (1994, eq 2.102).

    C12 = -m S(nu1) - m S(nu2) S(r_G), C21 = -C12^T, C22 = -S(I_O nu2), upper-left block zero; it is
    skew-symmetric, so nu^T C_b(nu) nu = 0. Written entry by entry (S(w) S(r) = r w^T - (w . r) I) because
    this runs four times per RK4 sub-step.
    """
    u, v, w, p, q, r = nu.tolist()
    x, y, z = r_G.tolist()
    a, b, c = (I_O @ nu[3:]).tolist()
    d = x * p + y * q + z * r
    c11, c12, c13 = m * (d - x * p), m * (w - x * q), -m * (v + x * r)
    c21, c22, c23 = -m * (w + y * p), m * (d - y * q), m * (u - y * r)
    c31, c32, c33 = m * (v - z * p), -m * (u + z * q), m * (d - z * r)
    return np.array([[0.0, 0.0, 0.0, c11, c12, c13],
                     [0.0, 0.0, 0.0, c21, c22, c23],
                     [0.0, 0.0, 0.0, c31, c32, c33],
                     [-c11, -c21, -c31, 0.0, c, -b],
                     [-c12, -c22, -c32, -c, 0.0, a],
                     [-c13, -c23, -c33, b, -a, 0.0]])


def C_a(nu, M_a):
    """Added-mass Coriolis-centripetal matrix, eq (9), with c_a = M_a nu for a positive M_a.

    C_a = [[0, -S(c_a1)], [-S(c_a1), -S(c_a2)]]: the pattern of eq (9) (Fossen 1994, eq 2.107, written for
    negative derivatives) with c_a replaced by -c_a, so that C_a(nu) nu = [w x c_a1; v x c_a1 + w x c_a2]
    (Kirchhoff). Skew-symmetric.
    """
    a1, a2, a3, a4, a5, a6 = (M_a @ nu).tolist()
    return np.array([[0.0, 0.0, 0.0, 0.0, a3, -a2],
                     [0.0, 0.0, 0.0, -a3, 0.0, a1],
                     [0.0, 0.0, 0.0, a2, -a1, 0.0],
                     [0.0, a3, -a2, 0.0, a6, -a5],
                     [-a3, 0.0, a1, -a6, 0.0, a4],
                     [a2, -a1, 0.0, a5, -a4, 0.0]])


def D_q(nu_abs, D_q):
    """Quadratic damping matrix of eq (11): row i is |nu|^T D_q[i], D_q of shape (6, 6, 6)."""
    return nu_abs @ D_q


def F_b(eta, W, W_w, r_G, r_B):
    """Restoring vector of eq (12) (Fossen's g(eta)); W weight, W_w buoyancy, B = centre of buoyancy.

    It enters eq (1) with a minus sign: a vehicle with W > W_w sinks (+z), G below B rights it.
    """
    sphi, cphi = math.sin(eta[3]), math.cos(eta[3])
    sth, cth = math.sin(eta[4]), math.cos(eta[4])
    dW = W - W_w
    mx = W * r_G[0] - W_w * r_B[0]
    my = W * r_G[1] - W_w * r_B[1]
    mz = W * r_G[2] - W_w * r_B[2]
    return np.array([
        dW * sth,
        -dW * cth * sphi,
        -dW * cth * cphi,
        -my * cth * cphi + mz * cth * sphi,
        mz * sth + mx * cth * cphi,
        -my * sth - mx * cth * sphi,
    ])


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
        data = YAML(typ="safe").load(path.read_text())
        try:
            body, env, payload = data["rigid_body"], data["environment"], data["payload"]
            return cls(
                m=body["mass"], r_G=body["r_G"], r_B=body["r_B"], I_O=inertia_matrix(**body["inertia_O"]),
                V=body["volume"], rho=env["rho"], g=env["g"],
                M_a=_matrix_or_derivatives(data, "added_mass", ADDED_MASS_NAMES),
                D_l=_matrix_or_derivatives(data, "linear_damping", LINEAR_DAMPING_NAMES),
                D_q=_quadratic_damping(data, "quadratic_damping", QUADRATIC_DAMPING_NAMES),
                r_p=payload["grip_point"], rho_p=payload["density"],
            )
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
    """(v_c, v_c_dot) as two lists of 3 floats, or None when both are absent or zero (still water)."""
    if v_c is None and v_c_dot is None:
        return None
    v_c, v_c_dot = _ned(v_c), _ned(v_c_dot)
    if not (any(v_c) or any(v_c_dot)):
        return None
    if not math.isfinite(sum(v_c) + sum(v_c_dot)):
        raise ValueError(f"the sea current must be finite, got v_c = {v_c} m/s, v_c_dot = {v_c_dot} m/s2")
    return v_c, v_c_dot


def _ned(a):
    """A NED vector of the current as a list of 3 floats (None: zero)."""
    if a is None:
        return [0.0, 0.0, 0.0]
    a = np.asarray(a, dtype=float)
    if a.shape != (3,):
        raise ValueError(f"the sea current and its rate must have 3 NED entries, got {a.tolist()}")
    return a.tolist()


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
        self.eta = np.zeros(6) if eta0 is None else np.array(eta0, dtype=float)
        self.nu = np.zeros(6) if nu0 is None else np.array(nu0, dtype=float)
        if self.eta.shape != (6,) or self.nu.shape != (6,):
            raise ValueError(f"eta0 and nu0 must have 6 entries, got {self.eta.shape} and {self.nu.shape}")
        self._zero6 = np.zeros(6)
        self._update_mass(0.0)
        self._check_state(self.eta, self.nu, None, None, None)

    def set_payload(self, mass):
        """Set the payload mass (kg) held at r_p; mass properties and M^-1 are recomputed only on a change."""
        mass = float(mass)
        if not math.isfinite(mass) or mass < 0.0:
            raise ValueError(f"payload mass must be finite and >= 0 kg, got {mass}")
        if mass != self.payload_mass:
            self._update_mass(mass)

    def _update_mass(self, mass):
        props = with_payload(self.params, mass)
        M = M_b(props.m, props.r_G, props.I_O) + self.params.M_a
        try:
            np.linalg.cholesky(M)
        except np.linalg.LinAlgError:
            raise ValueError(f"M = M_b + M_a (eq 3) is not positive definite with a payload of {mass} kg:\n{M}") \
                from None
        self.payload_mass = mass
        self.mass_properties = props
        self.M = M
        self._M_inv = np.linalg.inv(M)

    def kinetic_energy(self, nu):
        """0.5 nu^T M nu with the current M (eq 3)."""
        return 0.5 * nu @ self.M @ nu

    def _nu_dot(self, eta, nu, force):
        """nu_dot from eq (1); force = F_c + F_t."""
        p, par = self.mass_properties, self.params
        C_D = C_b(nu, p.m, p.r_G, p.I_O) + C_a(nu, par.M_a) + par.D_l + D_q(np.abs(nu), par.D_q)
        return self._M_inv @ (force - C_D @ nu - F_b(eta, p.W, p.W_w, p.r_G, p.r_B))

    def _nu_dot_current(self, eta, nu, force, v_c, v_c_dot, s):
        """nu_dot in the NED current v_c + s v_c_dot, from Fossen's (2011) eq (10.1) with the terms of eq (1),

            M_b nu_dot + C_b(nu) nu + M_a nu_r_dot + [C_a(nu_r) + D_l + D_q(|nu_r|)] nu_r + F_b(eta) = force

        and nu_r_dot = nu_dot - nu_c_dot (current.py), that is, with M = M_b + M_a,
            M nu_dot = force - C_b(nu) nu - [C_a(nu_r) + D_l + D_q(|nu_r|)] nu_r - F_b(eta) + M_a nu_c_dot.
        """
        p, par = self.mass_properties, self.params
        nu_r, nu_c_dot = relative_velocity(eta, nu, v_c, v_c_dot, s)
        hydro = (C_a(nu_r, par.M_a) + par.D_l + D_q(np.abs(nu_r), par.D_q)) @ nu_r
        rigid = C_b(nu, p.m, p.r_G, p.I_O) @ nu
        return self._M_inv @ (force - rigid - hydro - F_b(eta, p.W, p.W_w, p.r_G, p.r_B) + par.M_a @ nu_c_dot)

    def _x_dot(self, x, force):
        """d/dt [eta; nu] for the RK4 stages."""
        eta, nu = x[:6], x[6:]
        return np.concatenate((eta_dot(eta, nu), self._nu_dot(eta, nu, force)))

    def _x_dot_current(self, x, force, v_c, v_c_dot, s):
        """d/dt [eta; nu] for the RK4 stages in a current: eta_dot = J(eta) nu is the motion over ground."""
        eta, nu = x[:6], x[6:]
        return np.concatenate((eta_dot(eta, nu), self._nu_dot_current(eta, nu, force, v_c, v_c_dot, s)))

    def derivatives(self, eta, nu, tau, F_c, v_c=None, v_c_dot=None):
        """(eta_dot, nu_dot) of eqs (2) and (1) for thrust tau = F_t and umbilical force F_c (body frame),
        in the NED sea current v_c (m/s) changing at the rate v_c_dot (m/s^2) (None: zero)."""
        eta, nu = np.asarray(eta, dtype=float), np.asarray(nu, dtype=float)
        force = np.asarray(tau, dtype=float) + F_c
        current = _current(v_c, v_c_dot)
        if current is None:
            return eta_dot(eta, nu), self._nu_dot(eta, nu, force)
        return eta_dot(eta, nu), self._nu_dot_current(eta, nu, force, *current, 0.0)

    def step(self, h, tau, F_c=None, t=None, v_c=None, v_c_dot=None):
        """Advance by h with tau and F_c held constant: n_substeps classic RK4 steps of h / n_substeps.

        v_c is the sea current (NED, m/s) at the start of the step and v_c_dot (m/s^2) its constant rate
        over the step, so the current at time s into the step is v_c + s v_c_dot (None: zero). Without a
        current (both absent or zero) the still-water expressions of eq (1) are evaluated unchanged.
        t (the time at the start of the step) only labels error messages. On a VehicleStateError the
        state is left at its value before the step.
        """
        force = np.asarray(tau, dtype=float) + (self._zero6 if F_c is None else F_c)
        dt = h / self.n_substeps
        x = np.concatenate((self.eta, self.nu))
        current = _current(v_c, v_c_dot)
        if current is None:
            for _ in range(self.n_substeps):
                k1 = self._x_dot(x, force)
                k2 = self._x_dot(x + 0.5 * dt * k1, force)
                k3 = self._x_dot(x + 0.5 * dt * k2, force)
                k4 = self._x_dot(x + dt * k3, force)
                x = x + dt / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
        else:
            x = self._rk4_current(x, force, dt, *current)
        eta, nu = x[:6], x[6:]
        self._check_state(eta, nu, force, t, h)
        self.eta, self.nu = eta, nu

    def _rk4_current(self, x, force, dt, v_c, v_c_dot):
        """The RK4 sub-steps of `step` in a current; each stage sees the current at its own time s."""
        f = self._x_dot_current
        for i in range(self.n_substeps):
            s = i * dt
            k1 = f(x, force, v_c, v_c_dot, s)
            k2 = f(x + 0.5 * dt * k1, force, v_c, v_c_dot, s + 0.5 * dt)
            k3 = f(x + 0.5 * dt * k2, force, v_c, v_c_dot, s + 0.5 * dt)
            k4 = f(x + dt * k3, force, v_c, v_c_dot, s + dt)
            x = x + dt / 6.0 * (k1 + 2.0 * (k2 + k3) + k4)
        return x

    def _check_state(self, eta, nu, force, t, h):
        """Raise VehicleStateError if (eta, nu) is non-finite or |theta| >= theta_max (h None: initial state)."""
        theta = eta[4]
        if math.isfinite(eta.sum() + nu.sum()) and abs(theta) < self.theta_max:
            return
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
