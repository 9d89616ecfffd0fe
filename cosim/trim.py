"""The static equilibrium (trim) of a scenario's vehicle and arm in their start pose: `python -m cosim trim
SCENARIO`, and the scenario key `initial: trim` (docs/scenario.md, "Trim").

At zero velocity and acceleration the wrench on the vehicle at O' (body frame) is

    F(phi, theta) = -F_b(eta) + F_arm(eta) + F_const

-F_b: the vehicle's weight and buoyancy (eq 12 on the physical side, fmus/vehicle/equations.py), with a payload
input's point mass if one is given; F_arm: the arm's links' weight and buoyancy in its start pose q_j_0
(fmus/manipulator/dynamics.py static_wrench; the manipulator unit's parameters, mount and links); F_const: the
vehicle's unconnected tau_*, F_c_* and F_m_* inputs at their start values (body frame, at O'). The trim solves
K = M = 0 for (phi, theta) from level (x, y, z, psi: the start values); it is stable when the restoring
stiffness -d(K, M)/d(phi, theta) is positive definite. Left over: the force (reported in NED: Z < 0 rises)
and the yaw moment N. The vehicle and arm are built in this process from the scenario's resolved parameters
(defaults, a `data:` file, `parameters:`), whatever mode the scenario runs in.
"""
import math
import types
from dataclasses import dataclass

import numpy as np

from .errors import CosimError

VEHICLES = ("vehicle", "vehicle_no_arm")
ARMS = ("manipulator",)
DOF = ("X", "Y", "Z", "K", "M", "N")


@dataclass
class Trim:
    vehicle: str              # the vehicle unit's name
    arm: str | None           # the arm unit's name, if any
    phi: float                # rad
    theta: float              # rad
    wrench: np.ndarray        # (6,) N, N m: the net wrench at the trim, body frame at O'
    force_ned: np.ndarray     # (3,) N: its force in NED
    heave_velocity: float     # m/s (NED, > 0 sinks): D_l w + D_q w |w| = Z
    residual: float           # N m: max |K|, |M| at the solution
    stiffness: np.ndarray     # (2, 2) N m/rad: -d(K, M)/d(phi, theta)
    stable: bool
    constant: np.ndarray      # (6,) the constant inputs F_const

    def lines(self):
        Z = self.force_ned[2]
        eig = np.linalg.eigvalsh(0.5 * (self.stiffness + self.stiffness.T))
        out = [f"trim of {self.vehicle!r}" + (f" with the arm {self.arm!r} in its start pose" if self.arm else
                                               " (no arm unit)"),
               f"  roll  {math.degrees(self.phi):+.6f} deg",
               f"  pitch {math.degrees(self.theta):+.6f} deg",
               f"  Z     {Z:+.6f} N (NED: net vertical force, {'rises' if Z < 0 else 'sinks' if Z > 0 else 'neutral'})",
               f"  heave velocity at which damping balances Z: {self.heave_velocity:+.5f} m/s (NED, > 0 sinks)",
               f"  residual: K, M {self.residual:.3g} N m; left: X {self.force_ned[0]:+.4g} N, Y "
               f"{self.force_ned[1]:+.4g} N (NED), N {self.wrench[5]:+.4g} N m",
               f"  restoring stiffness (roll, pitch) {eig[0]:.4g}, {eig[1]:.4g} N m/rad: "
               + ("stable" if self.stable else "UNSTABLE: not a stable equilibrium (G above B?)")]
        if np.any(self.constant):
            out.append("  constant inputs F_const: " + ", ".join(f"{d} {v:+.4g}" for d, v in zip(DOF, self.constant)
                                                                if v))
        return out


def _resolved(unit, rows):
    """{parameter or input name: value}: the unit's start values, overlaid with the scenario's rows."""
    values = {name: var.start for name, var in unit.variables.items() if var.causality in ("parameter", "input")}
    values.update({var.name: value for var, value in rows})
    return values


def _units_of(scenario, kinds):
    return [name for name, spec in scenario.spec.units.items() if spec.builtin in kinds]


def vehicle_unit(scenario):
    """The name of the scenario's one built-in vehicle unit, or a CosimError."""
    found = _units_of(scenario, VEHICLES)
    if len(found) != 1:
        raise CosimError(f"the scenario has {'no' if not found else len(found)} built-in vehicle unit(s) "
                         f"({' or '.join(VEHICLES)}){': ' + ', '.join(found) if found else ''}",
                         where=scenario.where("units"),
                         hint="a trim needs exactly one `builtin: vehicle` or `builtin: vehicle_no_arm`")
    return found[0]


def solve(scenario, units, start_values, connections):
    """The Trim of a built System's parts (units, start values, connections), before initialisation."""
    from fmus.manipulator.dynamics import static_wrench
    from fmus.manipulator.slave import Manipulator
    from fmus.vehicle.equations import F_b
    from fmus.vehicle.parameters import with_payload
    from fmus.vehicle.slave import Vehicle
    from scipy.optimize import root

    name = vehicle_unit(scenario)
    q = _resolved(units[name], start_values.get(name, ()))
    connected = {c.dst_var.name for c in connections if c.dst == name}
    try:
        params = Vehicle.parameters(types.SimpleNamespace(par=q))
    except ValueError as exc:
        raise CosimError(f"the vehicle {name!r}: {exc}", where=scenario.where("units", name)) from None
    payload = 0.0 if "payload_mass" in connected else float(q.get("payload_mass", 0.0))
    props = with_payload(params, payload)
    constant = np.zeros(6)
    for prefix in ("tau_", "F_c_", "F_m_"):
        for i, d in enumerate(DOF):
            if prefix + d not in connected:
                constant[i] += float(q.get(prefix + d, 0.0))
    arms = _units_of(scenario, ARMS)
    if len(arms) > 1:
        raise CosimError(f"the scenario has {len(arms)} arm units ({', '.join(arms)}); a trim takes at most one",
                         where=scenario.where("units"))
    arm = None
    if arms:
        a = _resolved(units[arms[0]], start_values.get(arms[0], ()))
        try:
            arm_data = Manipulator.arm_data(types.SimpleNamespace(par=a))
        except ValueError as exc:
            raise CosimError(f"the arm {arms[0]!r}: {exc}", where=scenario.where("units", arms[0])) from None
        arm = (arm_data, np.array([a[f"q_{j}_0"] for j in range(1, 5)]), a["rho"], a["g"])
    eta0 = np.array([q[f"{n}_0"] for n in ("x", "y", "z", "phi", "theta", "psi")], dtype=float)

    def wrench(angles):
        eta = eta0.copy()
        eta[3], eta[4] = angles
        F = -F_b(eta, props.W, props.W_w, props.r_G, props.r_B) + constant
        if arm is not None:
            F = F + static_wrench(arm[0], arm[1], eta, arm[2], arm[3])
        return F

    solution = root(lambda x: wrench(x)[3:5], np.zeros(2), method="hybr", options={"xtol": 1e-14})
    angles = solution.x
    # hybr may stop at 'xtol too small' on a solution already exact to round-off: judged by its residual
    converged = solution.success or bool(np.all(np.isfinite(angles)) and np.max(np.abs(wrench(angles)[3:5])) < 1e-9)
    if not converged or not np.all(np.isfinite(angles)) or np.max(np.abs(angles)) > np.radians(85.0):
        raise CosimError(f"no trim found for {name!r} ({solution.message.strip()}; last roll, pitch "
                         f"{np.degrees(angles[0]):.3g}, {np.degrees(angles[1]):.3g} deg)",
                         where=scenario.where("units", name),
                         hint="check that G lies below B (a vehicle with G above B has no stable level trim)")
    h = 1e-6
    J = np.column_stack([(wrench(angles + h * e)[3:5] - wrench(angles - h * e)[3:5]) / (2 * h) for e in np.eye(2)])
    stiffness = -J
    stable = bool(np.all(np.linalg.eigvalsh(0.5 * (stiffness + stiffness.T)) > 0.0) and np.linalg.det(stiffness) > 0)
    F = wrench(angles)
    eta = eta0.copy()
    eta[3], eta[4] = angles
    from fmus.common.kinematics import J as J_eta
    force_ned = J_eta(eta)[:3, :3] @ F[:3]
    d, dq = params.D_l[2, 2], params.D_q[2, 2, 2]
    Z = force_ned[2]
    if dq > 0.0:
        w = math.copysign((-d + math.sqrt(d * d + 4.0 * dq * abs(Z))) / (2.0 * dq), Z)
    else:
        w = Z / d if d > 0.0 else math.copysign(math.inf, Z) if Z else 0.0
    return Trim(name, arms[0] if arms else None, float(angles[0]), float(angles[1]), F, force_ned, w,
                float(np.max(np.abs(F[3:5]))), stiffness, stable, constant)


def apply(scenario, units, start_values, connections):
    """`initial: trim`: the vehicle's phi_0 and theta_0 start values from its Trim (added to start_values)."""
    wanted = [name for name, spec in scenario.spec.units.items() if spec.initial == "trim"]
    for name in wanted:
        if scenario.spec.units[name].builtin not in VEHICLES:
            raise scenario.error(("units", name, "initial"), f"`initial: trim` is a key of the vehicle unit; "
                                 f"{name!r} is not a built-in vehicle",
                                 hint="put it under the vehicle unit, or at the scenario's top level")
    if not wanted and scenario.spec.initial != "trim":
        return None
    name = vehicle_unit(scenario)
    keys = ("units", name, "initial") if name in wanted else ("initial",)
    for var_name in ("phi_0", "theta_0"):
        if var_name in scenario.spec.units[name].parameters:
            raise scenario.error(("units", name, "parameters", var_name), f"{name}.{var_name} is given, and "
                                 f"`initial: trim` ({scenario.where(*keys)}) sets it too",
                                 hint="give one of them: the trim's roll and pitch, or your own")
    trim = solve(scenario, units, start_values, connections)
    if not trim.stable:
        raise scenario.error(keys, "the trim of the vehicle is not a stable equilibrium: "
                             + "; ".join(line.strip() for line in trim.lines()[1:3]),
                             hint="check the centres of gravity and buoyancy (`python -m cosim trim`)")
    variables = units[name].variables
    start_values.setdefault(name, []).extend([(variables["phi_0"], trim.phi), (variables["theta_0"], trim.theta)])
    return trim
