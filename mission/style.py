"""The one style of the project's figures: sizes, fonts, colours and line styles; every figure is saved as
PNG and SVG at DPI (matplotlib's Agg backend, no display needed)."""
from contextlib import contextmanager
from pathlib import Path

DPI = 200
FORMATS = ("png", "svg")
WIDTH = 8.0                     # in, a full-width figure
TALL = (WIDTH, 8.0)             # the tracking figures: four axes above one another
WIDE = (WIDTH + 2.2, 4.4)       # the thrust figures: the thrusts and the bank's layout beside them
SQUARE = (WIDTH, 6.5)           # the path figures

RC = {
    "font.size": 9, "axes.titlesize": 10, "axes.labelsize": 9, "legend.fontsize": 8,
    "xtick.labelsize": 8, "ytick.labelsize": 8, "figure.titlesize": 11,
    "lines.linewidth": 1.3, "axes.grid": True, "grid.alpha": 0.3, "grid.linewidth": 0.6,
    "legend.framealpha": 0.9, "axes.spines.top": False, "axes.spines.right": False,
    "savefig.dpi": DPI, "svg.fonttype": "none",
}

REFERENCE = {"color": "black", "linestyle": "--", "linewidth": 1.0, "zorder": 3}   # over the actual
ACTUAL = {"color": "tab:blue", "linewidth": 1.6}
ERROR = {"color": "tab:red", "linewidth": 1.0}
U16 = {"color": "tab:purple", "linewidth": 1.6}
PICKUP = {"color": "tab:green", "linestyle": ":", "linewidth": 1.6}
LINES = ("tab:blue", "tab:orange", "tab:purple", "tab:red", "tab:brown")   # curves beside PICKUP: never its green
BURST = {"color": "tab:orange", "alpha": 0.18, "linewidth": 0}
RUNS = ("tab:blue", "tab:red")          # compared runs, A and B
THRUSTERS = {1: "tab:blue", 2: "tab:orange", 3: "tab:purple", 4: "tab:red",    # never PICKUP's green
             5: "tab:blue", 6: "tab:orange", 7: "tab:purple", 8: "tab:red"}
# a set of coinciding curves: the first wide and pale beneath, the others dashed and thin on top
PAIR = ({"linestyle": "-", "linewidth": 3.2, "alpha": 0.45}, {"linestyle": (0, (4, 2)), "linewidth": 1.2},
        {"linestyle": (0, (1, 1.5)), "linewidth": 1.2}, {"linestyle": (0, (6, 2, 1, 2)), "linewidth": 1.0})


def pyplot():
    """matplotlib.pyplot on the Agg backend."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


@contextmanager
def styled():
    """pyplot with the project's style in force (figures made inside keep it)."""
    plt = pyplot()
    with plt.rc_context(RC):
        yield plt


def save(fig, out_dir, stem, name):
    """Write `fig` as <stem>_<name>.png and .svg in out_dir at DPI, close it; return the two paths."""
    plt = pyplot()
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    written = []
    for fmt in FORMATS:
        target = out_dir / f"{stem}_{name}.{fmt}"
        fig.savefig(target, dpi=DPI, metadata={"Date": None} if fmt == "svg" else None)
        written.append(target)
    plt.close(fig)
    return written


def pickup_lines(ax, pickups, labelled=True):
    """A vertical line at every pick-up [(time, mass)], each with its legend entry ("pick-up 1 kg at 71 s")."""
    from .run_info import pickup_label

    for time, mass in pickups:
        ax.axvline(time, label=pickup_label(time, mass) if labelled else None, **PICKUP)
