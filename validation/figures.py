"""A trial's figure: pitch, roll and heave displacement measured, ours and the authors' simulation's;
the recorded and replayed joints beneath (docs/validation.md)."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from .evaluate import authors_attitude  # noqa: E402
from .frames import interpolate_attitude, zup_to_ned  # noqa: E402
from .joints import model_joints  # noqa: E402

MEASURED, OURS, THEIRS = "#222222", "#1f77b4", "#d62728"
TITLE_FLAGS = ("flip", "released", "recording", "no metadata", "left out")   # the flags a title shows


def trial_figure(trial, columns, rows, record, path):
    """Write the trial's figure (PNG, 150 dpi) to `path`."""
    t = rows[:, 0]
    col = {name: rows[:, i] for i, name in enumerate(columns)}
    measured = interpolate_attitude(t, trial)
    fig, axes = plt.subplots(4, 1, figsize=(9, 9.5), sharex=True, height_ratios=(1, 1, 0.8, 1))
    ours, theirs = record["ours"], record.get("theirs")
    for ax, index, name in ((axes[0], 1, "theta"), (axes[1], 0, "phi")):
        label = "pitch" if name == "theta" else "roll"
        key = f"{label}_rmse"
        ax.plot(t, np.degrees(measured[:, index]), color=MEASURED, lw=1.2, label="measured (motion capture)")
        ax.plot(t, np.degrees(col[f"vehicle.{name}"]), color=OURS, lw=1.2, label=f"ours (RMSE {ours[key]:.2f} deg)")
        if theirs and trial.authors_sim is not None:
            sim = trial.authors_sim
            inside = (t >= sim.t[0]) & (t <= sim.t[-1])
            their = authors_attitude(sim, t[inside])[1 if name == "theta" else 0]
            ax.plot(t[inside], np.degrees(their), color=THEIRS, lw=1.0, ls="--",
                    label=f"authors' simulator ({theirs[key]:.2f} deg)")
        ax.set_ylabel(f"{label} (deg)")
        ax.legend(loc="best", fontsize=8, frameon=False)
        ax.grid(alpha=0.3)
    z_meas = np.interp(t, trial.mocap.t, zup_to_ned(trial.mocap.position)[:, 2])
    axes[2].plot(t, -(z_meas - z_meas[0]), color=MEASURED, lw=1.2, label="measured")
    axes[2].plot(t, -(col["vehicle.z"] - col["vehicle.z"][0]), color=OURS, lw=1.2,
                 label=f"ours (RMSE {ours['heave_rmse']:.3f} m)")
    axes[2].set_ylabel("rise (m)")
    axes[2].legend(loc="best", fontsize=8, frameon=False)
    axes[2].grid(alpha=0.3)
    t_log, q_log, _ = model_joints(trial.joints)
    for j in range(4):
        line, = axes[3].plot(t, np.degrees(col[f"manipulator.q_{j + 1}"]), lw=1.2, label=f"q_{j + 1}")
        axes[3].plot(t_log, np.degrees(q_log[:, j]), ".", ms=1.5, color=line.get_color())
    if trial.start_time is not None:
        for ax in axes:
            ax.axvline(trial.start_time, color="0.6", lw=0.8, ls=":")
        axes[3].plot([], [], color="0.6", lw=0.8, ls=":", label="arm start (metadata)")
    axes[3].set_ylabel("joints (deg)\nlines: replayed, dots: log")
    axes[3].legend(loc="best", fontsize=8, ncol=5, frameon=False)
    axes[3].grid(alpha=0.3)
    axes[3].set_xlabel("time on the trial's clock (s)")
    notable = [f for f in record["flags"] if any(k in f for k in TITLE_FLAGS)]
    fig.suptitle(f"Hinsdale trial {trial.id}" + (f": {'; '.join(notable)}" if notable else ""), fontsize=9)
    fig.tight_layout()
    fig.savefig(path, dpi=150)
    plt.close(fig)
