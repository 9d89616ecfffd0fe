"""The mission's metrics, printed in the run summary and stored in the sidecar, computed from the
recorded columns: saturation of the thrusters, tracking of the reference (section 4 of the paper:
heave and pitch errors, the response to a pick-up), the adaptation of U16(1,1) (figure 6), the arm, and
the controller's supervisor stages (docs/controller.md, section 10).

Each reporter looks for the columns it understands (by the interface names of docs/interfaces.md)
and returns nothing when they were not recorded.
"""
import re

import numpy as np

from fmus.controller.supervisor import CAUSES, STAGES

from .pickup import grasps


def saturation(columns, data):
    """Time each thruster spent saturated: the final value of every recorded `UNIT.t_sat_i`."""
    found = {}
    for index, name in enumerate(columns):
        match = re.fullmatch(r"(\w+)\.t_sat_(\d+)", name)
        if match and len(data):
            found.setdefault(match.group(1), {})[int(match.group(2))] = float(data[-1, index])
    metrics = {}
    for unit, times in found.items():
        metrics[f"{unit}.time_saturated_s"] = {str(i): t for i, t in sorted(times.items())}
        metrics[f"{unit}.time_any_saturated_s"] = _any_saturated(unit, columns, data)
    return metrics


def _any_saturated(unit, columns, data):
    flags = [i for i, name in enumerate(columns) if re.fullmatch(rf"{unit}\.sat_\d+", name)]
    if not flags or len(data) < 2:
        return None
    dt = np.diff(data[:, 0])
    return float(np.sum(dt * (data[1:, flags].max(axis=1) > 0.5)))


def thrust_load(columns, data, limits):
    """The largest thrust of any thruster as a fraction of its limit in that direction (`limits`: {unit:
    (forward, reverse) N}), with the thruster and the time: `UNIT.peak_thrust_fraction`."""
    metrics = {}
    for unit, (forward, reverse) in limits.items():
        found = [(int(m.group(1)), i) for i, name in enumerate(columns)
                 if (m := re.fullmatch(rf"{re.escape(unit)}\.f_(\d+)", name))]
        if not found or not len(data):
            continue
        f = data[:, [i for _, i in found]]
        load = np.where(f >= 0.0, f / forward, -f / reverse)
        row, col = np.unravel_index(int(np.argmax(load)), load.shape)
        metrics[f"{unit}.peak_thrust_fraction"] = {"max": float(load[row, col]), "thruster": found[col][0],
                                                    "time_s": float(data[row, 0])}
    return metrics


COMMISSIONING_S = 20.0      # tracking metrics start after the controller's commissioning phase
PICKUP_WINDOW_S = 10.0      # the heave deviation at a pick-up is judged over this window
RETURN_BAND_M = 0.02        # ... and the return under this band
SETTLED_WINDOW_S = 600.0    # runs of 20 min or more: how much the U_i still change over the last 10 min


def _column(columns, data, suffix):
    """The single recorded column whose name ends with `.suffix`, or None."""
    found = [i for i, name in enumerate(columns) if name.endswith("." + suffix)]
    return data[:, found[0]] if len(found) == 1 else None


def tracking(columns, data, pickups=()):
    """Tracking of the reference by the vehicle: columns `*.x .. *.psi` against `*.x_r .. *.psi_r`."""
    names = ("x", "y", "z", "phi", "theta", "psi")
    actual = [_column(columns, data, n) for n in names]
    reference = [_column(columns, data, f"{n}_r") for n in names]
    if any(c is None for c in actual + reference) or len(data) < 2:
        return {}
    t = data[:, 0]
    err = np.column_stack(actual) - np.column_stack(reference)
    err[:, 3:] = (err[:, 3:] + np.pi) % (2 * np.pi) - np.pi
    heave, pitch = np.abs(err[:, 2]), np.abs(err[:, 4])
    after = t > COMMISSIONING_S
    outside = after.copy()
    metrics = {}
    for t_pick in pickups:
        window = (t >= t_pick) & (t <= t_pick + PICKUP_WINDOW_S)
        outside &= ~window
        peak = float(heave[window].max()) if window.any() else None
        late = (t >= t_pick) & (heave >= RETURN_BAND_M)
        metrics.setdefault("pickups", []).append({
            "time_s": t_pick, "peak_heave_deviation_m": peak,
            "peak_pitch_deviation_deg": float(np.degrees(pitch[window].max())) if window.any() else None,
            "return_under_2cm_s": float(t[late].max() - t_pick) if late.any() else 0.0,
            "left_2cm_band": bool(late.any())})
    if outside.any():
        metrics["max_heave_error_m"] = float(heave[outside].max())
        metrics["max_pitch_error_deg"] = float(np.degrees(pitch[outside].max()))
        metrics["max_horizontal_error_m"] = float(np.hypot(err[outside, 0], err[outside, 1]).max())
        metrics["max_position_error_m"] = float(np.linalg.norm(err[outside, :3], axis=1).max())
    if after.any():
        metrics["max_pitch_error_after_commissioning_deg"] = float(np.degrees(pitch[after].max()))
        metrics["max_heave_error_after_commissioning_m"] = float(heave[after].max())
    rates = [_column(columns, data, f"{n}_r_dot") for n in names[:3]]
    if all(c is not None for c in rates):
        moving = np.linalg.norm(np.column_stack(rates), axis=1) > 1e-3
        if moving.any():
            metrics["rms_position_error_moving_m"] = float(np.sqrt(np.mean(np.sum(err[moving, :3] ** 2, axis=1))))
    return metrics


def adaptation(columns, data, pickups=()):
    """U16(1,1) (figure 6) before each pick-up and at the end, and its drift over the last 10 s."""
    u16 = _column(columns, data, "U16_11")
    if u16 is None or len(data) < 2:
        return {}
    t = data[:, 0]
    last = t >= t[-1] - 10.0
    metrics = {"U16_11_final": float(u16[-1]),
               "U16_11_change_last_10s_rel": float(np.ptp(u16[last]) / max(abs(u16[-1]), 1e-12))}
    for t_pick in pickups:
        metrics.setdefault("U16_11_before_pickups", []).append(float(u16[t < t_pick][-1]))
    norms = [(i, _column(columns, data, f"U_norm_{i}")) for i in range(1, 17)]
    if t[-1] - t[0] >= 2 * SETTLED_WINDOW_S and all(c is not None for _, c in norms):
        window = t >= t[-1] - SETTLED_WINDOW_S
        change = {i: float(np.ptp(c[window]) / max(abs(c[-1]), 1e-12)) for i, c in norms}
        worst = max(change, key=change.get)
        metrics["U_change_last_10min_rel"] = {"max": change[worst], "law": worst}
    return metrics


def supervisor(columns, data):
    """The adaptive controller's supervisor: every stage change (time, stage, cause) and the time spent
    out of `adapting`, from its recorded supervisor_stage and supervisor_cause (nothing if unrecorded)."""
    stage, cause = _column(columns, data, "supervisor_stage"), _column(columns, data, "supervisor_cause")
    if stage is None or cause is None or len(data) < 2:
        return {}
    t = data[:, 0]
    changes = np.flatnonzero(np.diff(stage) != 0) + 1
    events = [{"time_s": float(t[i]), "stage": STAGES[int(stage[i])], "cause": CAUSES[int(cause[i])]}
              for i in changes]
    result = {"changes": events, "time_not_adapting_s": float(np.sum(np.diff(t)[stage[:-1] > 0.5]))}
    detectors = {name: _column(columns, data, f"supervisor_{name}") for name in ("growth", "oscillation", "error")}
    if all(d is not None for d in detectors.values()) and any(np.any(d != 0.0) for d in detectors.values()):
        result["peaks"] = {name: float(np.abs(d).max()) for name, d in detectors.items()}   # on (off: all 0)
    return {"supervisor": result}


JOINT_MOVING = 1e-3         # rad/s: a joint turning faster than this is an arm motion


def _unit_columns(columns, data, unit, names):
    """{name: column} of `unit.name` for every name, or None when one is missing."""
    found = {n: columns.index(f"{unit}.{n}") for n in names if f"{unit}.{n}" in columns}
    return {n: data[:, i] for n, i in found.items()} if len(found) == len(names) else None


def manipulator(columns, data, vehicle=None):
    """The arm unit's grasp, wrench, joint torques and the excursion of the system's centre of gravity
    (columns of docs/manipulator.md's interface); `vehicle` = (mass kg, r_G m) of the vehicle without
    the arm, for the system's centre of gravity."""
    units = [name[:-len(".grasp_distance")] for name in columns if name.endswith(".grasp_distance")]
    metrics = {}
    for unit in units:
        col = _unit_columns(columns, data, unit, ["held_mass", "grasped", "grasp_distance", "grasp_misses",
                                                  "over_rating"])
        if col is None or len(data) < 2:
            continue
        closed = col["grasp_distance"] >= 0.0
        arm = {"grasp_succeeded": bool(col["grasped"].max() > 0.5),
               "grasp_distance_m": float(col["grasp_distance"][closed][0]) if closed.any() else None,
               "grasp_misses": int(col["grasp_misses"][-1]),
               "held_mass_kg": float(col["held_mass"].max()),
               "above_rated_lift": bool(col["over_rating"].max() > 0.5)}
        wrench = _unit_columns(columns, data, unit, [f"F_{d}" for d in "XYZKMN"])
        if wrench is not None:
            F = np.column_stack(list(wrench.values()))
            arm["peak_force_N"] = float(np.linalg.norm(F[:, :3], axis=1).max())
            arm["peak_moment_Nm"] = float(np.linalg.norm(F[:, 3:], axis=1).max())
        torques = _unit_columns(columns, data, unit, [f"tau_{j}" for j in range(1, 5)] + ["t_tau_sat"])
        if torques is not None:
            arm["peak_joint_torque_Nm"] = [float(np.abs(torques[f"tau_{j}"]).max()) for j in range(1, 5)]
            arm["time_torque_saturated_s"] = float(torques["t_tau_sat"][-1])
        mass = _unit_columns(columns, data, unit, ["m_arm", "x_G_arm", "y_G_arm", "z_G_arm"])
        if mass is not None and vehicle is not None:
            m_v, r_v = vehicle
            m_a = mass["m_arm"][:, None]
            r_a = np.column_stack([mass[f"{a}_G_arm"] for a in "xyz"])
            r_sys = (m_v * np.asarray(r_v) + m_a * r_a) / (m_v + m_a)
            arm["cg_excursion_m"] = float(np.linalg.norm(r_sys - r_sys[0], axis=1).max())
        metrics[unit] = arm
    return {"manipulator": metrics} if metrics else {}


def arm_motion(columns, data, pickups=()):
    """Tracking while an arm's joints move, outside the pick-up windows and after commissioning."""
    rates = [i for i, name in enumerate(columns) if re.fullmatch(r"\w+\.qd_\d", name)]
    names = ("z", "theta")
    actual = [_column(columns, data, n) for n in names]
    reference = [_column(columns, data, f"{n}_r") for n in names]
    if not rates or any(c is None for c in actual + reference) or len(data) < 2:
        return {}
    t = data[:, 0]
    moving = (np.abs(data[:, rates]).max(axis=1) > JOINT_MOVING) & (t > COMMISSIONING_S)
    for t_pick in pickups:
        moving &= ~((t >= t_pick) & (t <= t_pick + PICKUP_WINDOW_S))
    if not moving.any():
        return {}
    heave = np.abs(actual[0] - reference[0])[moving]
    pitch = np.abs((actual[1] - reference[1] + np.pi) % (2 * np.pi) - np.pi)[moving]
    return {"arm_moving_s": float(np.sum(np.diff(t, prepend=t[0])[moving])),
            "max_heave_error_arm_moving_m": float(heave.max()),
            "max_pitch_error_arm_moving_deg": float(np.degrees(pitch.max()))}


def compute(columns, rows, pickups=(), vehicle=None, thrust_limits=None, ended=None):
    """Every reporter's metrics; `pickups` are the times at which a payload_mass input changes (an arm
    unit's grasps, from its held_mass, are added); `vehicle` as for `manipulator`, `thrust_limits` as for
    `thrust_load`; `ended`: the time at which a run that did not complete stopped (None: it completed).
    A pick-up after the last recorded row is not reached: listed as such, and measured by no reporter."""
    data = np.asarray(rows, dtype=float).reshape(len(rows), len(columns))
    pickups = sorted(set(pickups) | {t for t, _ in grasps(columns, data)})
    last = data[-1, 0] if len(data) else -np.inf
    late = [t for t in pickups if t > last]
    metrics = {"pickups_not_reached": late} if late else {}
    if ended is not None:
        metrics["ended_early_s"] = float(ended)
    pickups = [t for t in pickups if t <= last]
    metrics.update(saturation(columns, data))
    metrics.update(thrust_load(columns, data, thrust_limits or {}))
    metrics.update(tracking(columns, data, pickups))
    metrics.update(adaptation(columns, data, pickups))
    metrics.update(arm_motion(columns, data, pickups))
    metrics.update(manipulator(columns, data, vehicle))
    metrics.update(supervisor(columns, data))
    return metrics


def describe(metrics):
    """Lines for the run summary."""
    lines = []
    if "ended_early_s" in metrics:
        lines.append(f"the run ended at t = {metrics['ended_early_s']:g} s, before its stop time: what follows "
                     "covers the time it ran")
    if "max_heave_error_m" in metrics:
        lines.append(f"tracking after t = {COMMISSIONING_S:g} s (outside the pick-up windows): max |heave error| "
                     f"{100 * metrics['max_heave_error_m']:.2f} cm, max |pitch error| "
                     f"{metrics['max_pitch_error_deg']:.3f} deg, max horizontal error "
                     f"{100 * metrics['max_horizontal_error_m']:.2f} cm, max position error "
                     f"{100 * metrics['max_position_error_m']:.2f} cm")
    if "rms_position_error_moving_m" in metrics:
        worst = metrics.get("max_pitch_error_after_commissioning_deg")
        heave = metrics.get("max_heave_error_after_commissioning_m")
        lines.append(f"RMS position error while moving {100 * metrics['rms_position_error_moving_m']:.2f} cm"
                     + ("" if worst is None else
                        f"; worst heave and pitch errors after t = {COMMISSIONING_S:g} s (pick-ups included) "
                        f"{100 * heave:.2f} cm, {worst:.3f} deg"))
    for t_pick in metrics.get("pickups_not_reached", []):
        lines.append(f"pick-up at t = {t_pick:g} s: not reached (the run ended before it)")
    for pick in metrics.get("pickups", []):
        if pick["peak_heave_deviation_m"] is not None:
            lines.append(f"pick-up at t = {pick['time_s']:g} s: peak heave deviation "
                         f"{100 * pick['peak_heave_deviation_m']:.2f} cm and pitch "
                         f"{pick['peak_pitch_deviation_deg']:.3f} deg within {PICKUP_WINDOW_S:g} s; "
                         + (f"back under {100 * RETURN_BAND_M:g} cm after {pick['return_under_2cm_s']:.2f} s"
                            if pick["left_2cm_band"] else f"never above {100 * RETURN_BAND_M:g} cm"))
    if "U16_11_final" in metrics:
        before = ", ".join(f"{v:.3f}" for v in metrics.get("U16_11_before_pickups", []))
        lines.append(f"U16(1,1): {before + ' before the pick-up, ' if before else ''}"
                     f"{metrics['U16_11_final']:.3f} at the end (changed by "
                     f"{100 * metrics['U16_11_change_last_10s_rel']:.2f} % over the last 10 s)")
    if "U_change_last_10min_rel" in metrics:
        change = metrics["U_change_last_10min_rel"]
        lines.append(f"change of any U_i over the last {SETTLED_WINDOW_S / 60:g} min: at most {100 * change['max']:.3f} % "
                     f"(U_{change['law']}; the largest relative change of a U_i's norm)")
    if "max_heave_error_arm_moving_m" in metrics:
        lines.append(f"while the arm moves ({metrics['arm_moving_s']:.1f} s outside the pick-up windows): max |heave "
                     f"error| {100 * metrics['max_heave_error_arm_moving_m']:.2f} cm, max |pitch error| "
                     f"{metrics['max_pitch_error_arm_moving_deg']:.3f} deg")
    sup = metrics.get("supervisor", {})
    if sup.get("changes"):                                 # (a supervisor off changes nothing)
        shown = [f"t = {e['time_s']:.2f} s {e['stage']}" + (f" ({e['cause']})" if e["cause"] else "")
                 for e in sup["changes"]]
        more = len(shown) - 8
        lines.append("supervisor: " + "; ".join(shown[:8]) + (f"; and {more} more" if more > 0 else "")
                     + f"; {sup['time_not_adapting_s']:.2f} s not adapting")
    elif "peaks" in sup:                                   # on and silent
        peaks = sup["peaks"]
        lines.append(f"supervisor: never left adapting (detector peaks: growth {peaks['growth']:.2f} 1/s, band "
                     f"energy {peaks['oscillation']:.4f}, error {peaks['error']:.2f} of its bound)")
    for unit, arm in metrics.get("manipulator", {}).items():
        distance = arm["grasp_distance_m"]
        if arm["grasp_succeeded"]:
            grasp = f"grasp held {arm['held_mass_kg']:g} kg, the jaw {1000 * distance:.1f} mm from the object"
        elif distance is None and "ended_early_s" in metrics:
            grasp = f"grasp not reached: the run ended at t = {metrics['ended_early_s']:g} s, before the jaws closed"
        elif distance is None:
            grasp = "GRASP NEVER TRIED: the jaws did not close"
        else:
            grasp = f"GRASP MISSED: the jaw closed {1000 * distance:.1f} mm from the object"
        if arm["grasp_misses"] and arm["grasp_succeeded"]:
            grasp += f" (after {arm['grasp_misses']} missed closing(s))"
        if arm["above_rated_lift"]:
            grasp += "; the object is above the arm's rated lift"
        lines.append(f"{unit}: {grasp}")
        if "peak_force_N" in arm:
            text = (f"{unit}: peak wrench on the vehicle {arm['peak_force_N']:.2f} N, "
                    f"{arm['peak_moment_Nm']:.3f} N m")
            if "peak_joint_torque_Nm" in arm:
                text += ("; peak joint torques " + ", ".join(f"{v:.2f}" for v in arm["peak_joint_torque_Nm"])
                         + f" N m; above the torque limit {arm['time_torque_saturated_s']:.2f} s")
            if "cg_excursion_m" in arm:
                text += f"; the system's centre of gravity moved up to {1000 * arm['cg_excursion_m']:.1f} mm"
            lines.append(text)
    for key, value in metrics.items():
        if key.endswith(".time_saturated_s"):
            unit = key.split(".")[0]
            worst = max(value.values()) if value else 0.0
            busy = ", ".join(f"#{i} {t:.2f} s" for i, t in value.items() if t > 0) or "none"
            total = metrics.get(f"{unit}.time_any_saturated_s")
            lines.append(f"saturation of {unit}: worst thruster {worst:.2f} s; per thruster: {busy}"
                         + (f"; any thruster {total:.2f} s" if total is not None else ""))
        if key.endswith(".peak_thrust_fraction"):
            lines.append(f"peak thrust of {key.split('.')[0]}: {100 * value['max']:.1f} % of its limit (thruster "
                         f"#{value['thruster']} at t = {value['time_s']:.2f} s)")
    return lines
