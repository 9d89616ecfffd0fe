"""Figures 4 and 5: the thrusts of the vertical (T5-T8) and horizontal (T1-T4) thrusters, with the bank's
layout beside them (a top view, from the geometry the configuration matrix B is built of:
fmus/common/bluerov2_heavy_thrusters.yaml, with the positions and directions the run's scenario gave).
The layout is drawn only for the project's own bank, as the run's sidecar names it: a vendor's bank (or
a CSV without its sidecar) gets its thrusts and a note that its layout is not known here.

Thrusters a symmetric path loads alike give the same curve: `coincidences` finds them (max |f_i - f_j|
under REL_TOL of the figure's range, from the start) and the figure draws such a set wide beneath, dashed
on top, and says so. `bursts` finds stretches where the thrusts ring (an oscillation well above the run's
usual level) away from the pick-ups, and the figure shades them with what the reference does meanwhile.
"""
import dataclasses
import re

import numpy as np

from cosim.keypaths import matching

from . import style
from .scene import VEHICLE_BOX

HORIZONTAL, VERTICAL = (1, 2, 3, 4), (5, 6, 7, 8)
REL_TOL = 1e-6              # of the range of the figure's thrusts
MIN_SHARE = 0.5             # a pair coincides when it does over at least this share of the run, from the start
HIGH_PASS = 0.5             # s, the moving average taken off to see the ringing
BURST_FLOOR = 0.1           # N, the least ringing amplitude (of any thruster) called a burst
BURST_FACTOR = 10.0         # times the run's median ringing amplitude
SETTLING = 10.0             # s after a pick-up (and 1 s before it) where the ringing is the pick-up's own
HEADROOM = 0.25            # of the thrusts' range, above them, for the labels
MOVING = 1e-3               # a reference rate above this (m/s, rad/s) counts as motion


def coincidences(t, forces, ids, rel_tol=REL_TOL, min_share=MIN_SHARE):
    """Sets of thrusters with identical curves: [(ids, until)], `until` the time they first differ (None:
    never), for pairs that coincide from the start over at least min_share of the run. forces (n, len(ids))."""
    forces = np.asarray(forces, dtype=float)
    scale = max(float(np.ptp(forces)), 1e-12)
    sets, taken = [], set()
    for a in range(len(ids)):
        if ids[a] in taken:
            continue
        members, until = [ids[a]], None
        for b in range(a + 1, len(ids)):
            if ids[b] in taken:
                continue
            differ = np.flatnonzero(np.abs(forces[:, a] - forces[:, b]) >= rel_tol * scale)
            end = t[differ[0]] if len(differ) else None
            if end is None or end - t[0] >= min_share * (t[-1] - t[0]):
                members.append(ids[b])
                until = end if until is None or (end is not None and end < until) else until
        if len(members) > 1:
            taken.update(members)
            sets.append((tuple(members), None if until is None else float(until)))
    return sets


def fast_part(t, forces, window=HIGH_PASS):
    """forces (n, k) less their moving average over `window`: what oscillates faster than it."""
    forces = np.asarray(forces, dtype=float).reshape(len(t), -1)
    dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
    width = max(3, int(round(window / dt)) | 1)
    padded = np.pad(forces, ((width // 2, width // 2), (0, 0)), mode="edge")
    kernel = np.ones(width) / width
    smooth = np.column_stack([np.convolve(padded[:, k], kernel, mode="valid") for k in range(forces.shape[1])])
    return forces - smooth


def ringing(t, forces):
    """(start times, amplitudes): per 1 s window the largest |fast_part| of any thruster."""
    fast = np.abs(fast_part(t, forces)).max(axis=1)
    starts = np.arange(np.floor(t[0]), t[-1], 1.0)
    return starts, np.array([fast[(t >= s) & (t < s + 1.0)].max(initial=0.0) for s in starts])


def bursts(t, forces, pickups=(), floor=BURST_FLOOR, factor=BURST_FACTOR):
    """[(start, stop, amplitude N)] of the stretches (whole seconds) where the thrusts ring above
    max(floor, factor x the run's median), outside [pick-up - 1 s, pick-up + SETTLING] and the first 2 s."""
    starts, amplitude = ringing(t, forces)
    if not len(starts):
        return []
    level = max(floor, factor * float(np.median(amplitude)))
    quiet = starts < t[0] + 2.0
    for time, _ in pickups:
        quiet |= (starts + 1.0 > time - 1.0) & (starts < time + SETTLING)
    loud = (amplitude > level) & ~quiet
    found, k = [], 0
    while k < len(loud):
        if loud[k]:
            end = k
            while end + 1 < len(loud) and loud[end + 1]:
                end += 1
            found.append((float(starts[k]), float(starts[end] + 1.0), float(amplitude[k:end + 1].max())))
            k = end
        k += 1
    return found


def frequency(t, forces, start, stop):
    """The dominant frequency (Hz) of the thrusts' fast part in [start, stop]."""
    inside = (t >= start) & (t <= stop)
    spectrum = np.abs(np.fft.rfft(fast_part(t, forces)[inside], axis=0)).sum(axis=1)
    return float(np.fft.rfftfreq(int(inside.sum()), float(np.median(np.diff(t))))[1:][np.argmax(spectrum[1:])])


def reference_phase(run, start, stop):
    """What the reference path does in [start, stop]: "turn on the spot (yaw rate up to 0.29 rad/s)", ...,
    from its recorded rates (reference.*_r_dot); None without them."""
    rates = {n: run.find(f"{n}_r_dot") for n in ("x", "y", "z", "theta", "psi")}
    if any(r is None for r in rates.values()):
        return None
    inside = (run.t >= start) & (run.t <= stop)
    peak = {n: float(np.abs(r[inside]).max()) for n, r in rates.items()}
    translating = max(peak["x"], peak["y"], peak["z"]) > MOVING
    if peak["psi"] > MOVING and not translating:
        return f"turn on the spot (yaw rate up to {peak['psi']:.2f} rad/s)"
    if translating:
        speed = float(np.hypot(np.hypot(rates["x"][inside], rates["y"][inside]), rates["z"][inside]).max())
        return f"travel along the path (up to {speed:.2f} m/s)"
    return "holding still" if peak["theta"] <= MOVING else "pitching on the spot"


def draw_layout(ax, data, ids):
    """A top view of the bank (bow up, starboard right): the vehicle's outline and thrusters `ids`,
    numbered, coloured as in the thrust plot; horizontal ones with an arrow along their thrust for f > 0,
    vertical ones a dot in a circle (thrust up, out of the page)."""
    from matplotlib.patches import Circle, Rectangle

    L, B, _ = VEHICLE_BOX
    ax.add_patch(Rectangle((-B / 2, -L / 2), B, L, fill=False, color="0.4", linewidth=1.0))
    ax.annotate("", xy=(0.0, L / 2 + 0.09), xytext=(0.0, L / 2 - 0.02),
                arrowprops={"arrowstyle": "-|>", "color": "0.4"})
    ax.text(0.0, L / 2 + 0.11, "bow (x)", ha="center", va="bottom", fontsize=7, color="0.3")
    for i in ids:
        x, y, _ = data.positions[i - 1]
        d = data.directions[i - 1] / np.linalg.norm(data.directions[i - 1])
        colour = style.THRUSTERS[i]
        if abs(d[2]) > 0.9:
            ax.add_patch(Circle((y, x), 0.035, fill=False, color=colour, linewidth=1.5))
            ax.plot(y, x, "o", color=colour, markersize=2.5)
        else:
            ax.annotate("", xy=(y + 0.12 * d[1], x + 0.12 * d[0]), xytext=(y, x),
                        arrowprops={"arrowstyle": "-|>", "color": colour, "linewidth": 1.6})
            ax.plot(y, x, "s", color=colour, markersize=4)
        ax.text(np.sign(y) * (B / 2 + 0.03), x, f"T{i}", color=colour, ha="left" if y > 0 else "right",
                va="center", fontsize=8, fontweight="bold")
    ax.set_aspect("equal")
    ax.set_xlim(-0.5, 0.5)
    ax.set_ylim(-0.4, 0.48)
    ax.set_xlabel("y starboard [m]", fontsize=7)
    ax.set_ylabel("x forward [m]", fontsize=7)
    ax.tick_params(labelsize=6)
    vertical = abs(data.directions[ids[0] - 1][2]) > 0.9
    ax.set_title("top view; " + ("circle: thrust up (-z) for f > 0" if vertical else "arrow: thrust for f > 0"),
                 fontsize=7)


def bank_layout(run, unit):
    """The ThrusterData of the bank whose thrusts `unit` outputs, when the run's sidecar says `unit` is the
    built-in `thrusters`: the project's data with the positions r[i,k] and directions d[i,k] the scenario
    gave it (patterns first, full names over them, as the scenario applies them); else None."""
    entry = run.unit(unit) if unit is not None else None
    if entry is None or entry.get("builtin") != "thrusters":
        return None
    from fmus.common.thruster_bank import load_thruster_data

    data = load_thruster_data()
    arrays = {"r": data.positions.copy(), "d": data.directions.copy()}
    names = [f"{a}[{i},{k}]" for a in arrays for i in range(1, len(data.positions) + 1) for k in (1, 2, 3)]
    parameters = entry.get("parameters", {})
    for pattern in sorted(parameters, key=lambda p: "*" not in p):
        for name in matching(pattern, names):
            a, i, k = re.fullmatch(r"([rd])\[(\d+),(\d)\]", name).groups()
            arrays[a][int(i) - 1, int(k) - 1] = float(parameters[pattern])
    return dataclasses.replace(data, positions=arrays["r"], directions=arrays["d"])


def place(data, i):
    """Where thruster i sits: "front stbd", "rear port", ... from its position (x forward, y starboard)."""
    x, y, _ = data.positions[i - 1]
    return ("front" if x > 0 else "rear") + (" stbd" if y > 0 else " port")


def _label(i, data):
    return f"f_{i} (T{i} {place(data, i)})" if data is not None else f"f_{i}"


def draw_unknown_layout(ax, run, unit):
    """The layout's panel for a bank not the project's: what it is, and that its layout is not drawn."""
    entry = run.unit(unit) if unit is not None else None
    if entry is None:
        why = "the run has no sidecar\n(.meta.json) naming its bank"
    else:
        source = str(entry.get("source") or entry.get("builtin") or "?").replace("\\", "/").rsplit("/", 1)[-1]
        why = f"'{unit}' is {source},\nnot the project's bank"
    ax.axis("off")
    ax.text(0.5, 0.6, f"layout not drawn:\n{why};\nits thrusters' places\nare not known here", ha="center",
            va="center", fontsize=8, color="0.3", transform=ax.transAxes)


def _coincide_text(sets):
    """One line per set: "f_5 = f_6 until t = 120 s", and what "=" means and how they are drawn."""
    lines = []
    for members, until in sets:
        when = "over the whole run" if until is None else f"until t = {until:.1f} s"
        lines.append(" = ".join(f"f_{i}" for i in members) + f" {when}")
    return "\n".join(lines + [f"(|f_i - f_j| < {REL_TOL:g} of the range;", "first wide, then dashed on top)"])


def thrust_figure(run, ids, what):
    """Fig. 4 or 5: the thrusts of thrusters `ids` over time (coinciding ones visibly paired, the pick-ups
    and the ringing bursts marked) and the bank's layout beside them (`bank_layout`: ours only)."""
    plt = style.pyplot()
    unit = run.unit_of(f"f_{ids[0]}")
    data = bank_layout(run, unit)
    forces = np.column_stack([run.find(f"f_{i}") for i in ids])
    sets = coincidences(run.t, forces, ids)
    fig = plt.figure(figsize=style.WIDE)
    grid = fig.add_gridspec(1, 2, width_ratios=(3.6, 1.0))
    ax, layout = fig.add_subplot(grid[0]), fig.add_subplot(grid[1])
    rank = {m: k for members, _ in sets for k, m in enumerate(members)}
    for col, i in enumerate(ids):
        pair = style.PAIR[rank[i]] if i in rank else {}
        ax.plot(run.t, forces[:, col], color=style.THRUSTERS[i], label=_label(i, data), **pair)
    style.pickup_lines(ax, run.pickups)
    ax.set_xlim(run.t[0], run.t[-1])
    low, high = ax.get_ylim()
    ax.set_ylim(low, high + HEADROOM * (high - low))         # room for the bursts' labels
    for start, stop, _ in bursts(run.t, bank_forces(run), run.pickups):
        _mark_burst(ax, run, forces, start, stop, high + 0.9 * HEADROOM * (high - low))
    if sets:
        layout.text(0.5, -0.3, _coincide_text(sets), transform=layout.transAxes, fontsize=7, ha="center",
                    va="top", bbox={"facecolor": "white", "edgecolor": "0.7"})
    ax.set_xlabel("time [s]")
    ax.set_ylabel("thrust [N]")
    ax.legend(loc="upper left", bbox_to_anchor=(0.0, -0.14), ncol=3, fontsize=7)
    ax.set_title(run.title(what), loc="left")
    if data is None:
        draw_unknown_layout(layout, run, unit)
    else:
        draw_layout(layout, data, ids)
    fig.tight_layout()
    return fig


def bank_forces(run):
    """(n, k) the thrusts of every recorded f_1..f_8 (a burst is the bank's: both figures mark it)."""
    return np.column_stack([f for f in (run.find(f"f_{i}") for i in HORIZONTAL + VERTICAL) if f is not None])


def _mark_burst(ax, run, forces, start, stop, y):
    """Shade a ringing burst and say what it is (frequency, amplitude of these thrusts) and what the
    reference does meanwhile."""
    phase = reference_phase(run, start, stop)
    hz = frequency(run.t, forces, start, stop)
    inside = (run.t >= start) & (run.t <= stop)
    amplitude = float(np.abs(fast_part(run.t, forces)[inside]).max())
    label = f"{hz:.0f} Hz ringing, +-{amplitude:.2f} N" + (f":\n{phase}" if phase else "")
    ax.axvspan(start, stop, label=f"ringing {start:g}-{stop:g} s", **style.BURST)
    late = stop > 0.5 * (run.t[0] + run.t[-1])
    ax.text(stop if late else start, y, label, ha="right" if late else "left", va="top", fontsize=7,
            color="tab:brown", bbox={"facecolor": "white", "edgecolor": "none", "alpha": 0.8, "pad": 1})
