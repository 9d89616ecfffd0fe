"""VehicleModel: the state (eta, nu) of eqs (1)-(2) with a payload that can change during the run,
advanced by the kernels of equations.py, and the checks of its domain (VehicleStateError)."""
import math

import numpy as np

from ..common.kinematics import eta_dot
from .equations import (M_b, advance_current, advance_into, body_parts, nu_dot, nu_dot_current, pack_body,
                        quadratic_terms, workspace)
from .parameters import with_payload


class VehicleStateError(ArithmeticError):
    """The integrated state left the model's domain (non-finite, or theta at the Euler-angle singularity)."""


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
