"""The paper's figures from a results CSV (matplotlib, no display needed).

fig3: pitch and heave, reference and actual; fig4: the 4 vertical thrusts; fig5: the 4 horizontal
thrusts; fig6: U16(1,1). Columns are found by their interface names (docs/interfaces.md); the pick-up
times come from the run's sidecar (*.meta.json), or an arm unit's grasps from its held_mass column, and
are marked on every figure. With an arm unit's columns,
also the arm's figures (mission/arm_figures.py: joints and wrench, the flight path in 3D).
"""
from pathlib import Path

import numpy as np

from cosim.errors import CosimError
from cosim.recorder import read_results

from .arm_figures import has_arm, plot_arm
from .pickup import grasps, pickups_from_meta

HORIZONTAL, VERTICAL = (1, 2, 3, 4), (5, 6, 7, 8)


def _find(header, suffix):
    found = [i for i, name in enumerate(header) if name.endswith("." + suffix)]
    return found[0] if found else None


def _mark(ax, pickups):
    for t in pickups:
        ax.axvline(t, color="tab:red", linestyle=":", linewidth=1)


def plot(path, out_dir=None):
    """Write fig3..fig6 PNGs (those whose columns are present) next to the CSV; return their paths."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    header, data, meta = read_results(path)
    found = sorted(pickups_from_meta(meta) + grasps(header, data))
    pickups = [time for time, _ in found]
    label = ", ".join(f"{mass:g} kg at t = {time:g} s" for time, mass in found if mass)
    out_dir = Path(out_dir) if out_dir else Path(path).parent
    out_dir.mkdir(parents=True, exist_ok=True)
    stem, t, written = Path(path).stem, data[:, 0], []

    def save(fig, name):
        target = out_dir / f"{stem}_{name}.png"
        fig.tight_layout()
        fig.savefig(target, dpi=120)
        plt.close(fig)
        written.append(target)

    cols = {n: _find(header, n) for n in ("theta", "theta_r", "z", "z_r", "U16_11")}
    if all(cols[n] is not None for n in ("theta", "theta_r", "z", "z_r")):
        fig, (a1, a2) = plt.subplots(2, 1, sharex=True, figsize=(8, 6))
        a1.plot(t, np.degrees(data[:, cols["theta_r"]]), "k--", label="reference")
        a1.plot(t, np.degrees(data[:, cols["theta"]]), "tab:blue", label="actual")
        a1.set_ylabel("pitch theta [deg]")
        a2.plot(t, data[:, cols["z_r"]], "k--", label="reference")
        a2.plot(t, data[:, cols["z"]], "tab:blue", label="actual")
        a2.set_ylabel("heave z [m] (down)")
        a2.invert_yaxis()
        a2.set_xlabel("time [s]")
        for ax in (a1, a2):
            _mark(ax, pickups)
            ax.grid(True, alpha=0.3)
            ax.legend(loc="best")
        a1.set_title(f"Fig. 3: pitch and heave ({label or 'no pick-up'})")
        save(fig, "fig3_pitch_heave")
    for name, ids, title in (("fig4_vertical_thrusts", VERTICAL, "Fig. 4: vertical thrusts"),
                             ("fig5_horizontal_thrusts", HORIZONTAL, "Fig. 5: horizontal thrusts")):
        idx = [_find(header, f"f_{i}") for i in ids]
        if all(i is not None for i in idx):
            fig, ax = plt.subplots(figsize=(8, 4))
            for i, col in zip(ids, idx):
                ax.plot(t, data[:, col], label=f"f_{i}")
            _mark(ax, pickups)
            ax.set_xlabel("time [s]")
            ax.set_ylabel("thrust [N]")
            ax.set_title(f"{title} ({label or 'no pick-up'})")
            ax.grid(True, alpha=0.3)
            ax.legend(loc="best", ncol=4)
            save(fig, name)
    if cols["U16_11"] is not None:
        fig, ax = plt.subplots(figsize=(8, 4))
        ax.plot(t, data[:, cols["U16_11"]], "tab:purple")
        _mark(ax, pickups)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("U16(1,1) [kg]")
        ax.set_title(f"Fig. 6: element (1,1) of U16 ({label or 'no pick-up'})")
        ax.grid(True, alpha=0.3)
        save(fig, "fig6_U16_11")
    if has_arm(header):
        written += plot_arm(path, out_dir, header, data)
    if not written:
        raise CosimError(f"{str(path)!r} has none of the columns the figures need",
                         hint="record reference.*, vehicle.*, thrusters.f_* and controller.U16_11")
    return written
