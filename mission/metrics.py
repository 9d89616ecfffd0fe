"""The mission's metrics, printed in the run summary and stored in the sidecar, computed from the
recorded columns: saturation of the thrusters, tracking of the reference (section 4 of the paper:
heave and pitch errors, the response to a pick-up), the adaptation of U16(1,1) (figure 6).

Each reporter looks for the columns it understands (by the interface names of docs/interfaces.md)
and returns nothing when they were not recorded.
"""
import re

import numpy as np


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
            "return_under_2cm_s": float(t[late].max() - t_pick) if late.any() else 0.0})
    if outside.any():
        metrics["max_heave_error_m"] = float(heave[outside].max())
        metrics["max_pitch_error_deg"] = float(np.degrees(pitch[outside].max()))
        metrics["max_horizontal_error_m"] = float(np.hypot(err[outside, 0], err[outside, 1]).max())
        metrics["max_position_error_m"] = float(np.linalg.norm(err[outside, :3], axis=1).max())
    if after.any():
        metrics["max_pitch_error_after_commissioning_deg"] = float(np.degrees(pitch[after].max()))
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


def compute(columns, rows, pickups=()):
    """Every reporter's metrics; `pickups` are the times at which a payload_mass input changes."""
    data = np.asarray(rows, dtype=float).reshape(len(rows), len(columns))
    metrics = saturation(columns, data)
    metrics.update(tracking(columns, data, pickups))
    metrics.update(adaptation(columns, data, pickups))
    return metrics


def describe(metrics):
    """Lines for the run summary."""
    lines = []
    if "max_heave_error_m" in metrics:
        lines.append(f"tracking after t = {COMMISSIONING_S:g} s (outside the pick-up windows): max |heave error| "
                     f"{100 * metrics['max_heave_error_m']:.2f} cm, max |pitch error| "
                     f"{metrics['max_pitch_error_deg']:.3f} deg, max horizontal error "
                     f"{100 * metrics['max_horizontal_error_m']:.2f} cm")
    if "rms_position_error_moving_m" in metrics:
        worst = metrics.get("max_pitch_error_after_commissioning_deg")
        lines.append(f"RMS position error while moving {100 * metrics['rms_position_error_moving_m']:.2f} cm"
                     + ("" if worst is None else
                        f"; worst pitch error after t = {COMMISSIONING_S:g} s {worst:.3f} deg"))
    for pick in metrics.get("pickups", []):
        if pick["peak_heave_deviation_m"] is not None:
            lines.append(f"pick-up at t = {pick['time_s']:g} s: peak heave deviation "
                         f"{100 * pick['peak_heave_deviation_m']:.2f} cm and pitch "
                         f"{pick['peak_pitch_deviation_deg']:.3f} deg within {PICKUP_WINDOW_S:g} s; back under "
                         f"{100 * RETURN_BAND_M:g} cm after {pick['return_under_2cm_s']:.2f} s")
    if "U16_11_final" in metrics:
        before = ", ".join(f"{v:.3f}" for v in metrics.get("U16_11_before_pickups", []))
        lines.append(f"U16(1,1): {before + ' before the pick-up, ' if before else ''}"
                     f"{metrics['U16_11_final']:.3f} at the end (changed by "
                     f"{100 * metrics['U16_11_change_last_10s_rel']:.2f} % over the last 10 s)")
    if "U_change_last_10min_rel" in metrics:
        change = metrics["U_change_last_10min_rel"]
        lines.append(f"adaptation over the last {SETTLED_WINDOW_S / 60:g} min: the U_i norms change by at most "
                     f"{100 * change['max']:.2f} % (U_{change['law']})")
    for key, value in metrics.items():
        if key.endswith(".time_saturated_s"):
            unit = key.split(".")[0]
            worst = max(value.values()) if value else 0.0
            busy = ", ".join(f"#{i} {t:.2f} s" for i, t in value.items() if t > 0) or "none"
            total = metrics.get(f"{unit}.time_any_saturated_s")
            lines.append(f"saturation of {unit}: worst thruster {worst:.2f} s; per thruster: {busy}"
                         + (f"; any thruster {total:.2f} s" if total is not None else ""))
    return lines
