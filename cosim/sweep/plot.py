"""Figures of a sweep table (matplotlib, no display needed): a metric against one varied parameter, one
line per value of a second, or a heat map of the metric over two parameters. Only the cases with
status ok are drawn; the title says how many others there were."""
import math
from pathlib import Path

from ..errors import CosimError
from .labels import quantity, scaled, unit_of

_NOT_METRICS = ("case", "status", "error", "key")


def _column(table, name, what):
    if name not in table.column_names:
        choices = [c for c in table.column_names if c not in _NOT_METRICS]
        raise CosimError(f"the table has no column {name!r} (the {what})",
                         hint="its columns are: " + ", ".join(choices))
    return table.column(name).to_pylist()


def plot_table(table, metric, x, by=None, y=None, hline=None, out=None):
    """Draw `metric` against parameter `x` (a line per value of `by`), or as a heat map over `x` and `y`;
    write the PNG to `out`; return its path."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    values, xs = _column(table, metric, "metric"), _column(table, x, "x parameter")
    second = _column(table, by or y, "second parameter") if (by or y) else [None] * len(xs)
    ok = [s == "ok" and isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
          for s, v in zip(_column(table, "status", "status"), values)]
    rows = [(a, b, v) for a, b, v, good in zip(xs, second, values, ok) if good]
    if not rows:
        raise CosimError(f"no finished case has a number for {metric!r}",
                         hint="check the table's status and error columns")
    skipped = len(values) - len(rows)
    label, factor = quantity(metric)
    x_label = quantity(x)[0]
    rows = [(a, b, scaled(v, factor)) for a, b, v in rows]
    fig, ax = plt.subplots(figsize=(8, 5))
    if y is None:
        for group in dict.fromkeys(b for _, b, _ in rows):
            points = sorted((a, v) for a, b, v in rows if b == group)
            repeated = len({a for a, _ in points}) < len(points)
            ax.plot([a for a, _ in points], [v for _, v in points], "o" if repeated else "o-", ms=4,
                    label=None if group is None else f"{quantity(by)[0]}: {group}")
        if hline is not None:
            ax.axhline(scaled(hline, factor), color="k", linestyle="--", linewidth=0.8,
                       label=f"target {scaled(hline, factor):g} {unit_of(metric)[0] or ''}".rstrip())
        ax.set_xlabel(x_label)
        ax.set_ylabel(label)
        ax.grid(True, alpha=0.3)
        if by is not None or hline is not None:
            ax.legend(loc="best")
    else:
        cols, lines = sorted(set(xs)), sorted(set(second))
        grid = [[math.nan] * len(cols) for _ in lines]
        for a, b, v in rows:
            if not math.isnan(grid[lines.index(b)][cols.index(a)]):
                raise CosimError(f"several cases have the same {x} and {y}: a heat map needs one per cell",
                                 hint="draw lines instead (`--by`), or a sweep with only these two axes")
            grid[lines.index(b)][cols.index(a)] = v
        image = ax.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
        ax.set_xticks(range(len(cols)), [f"{c:g}" if isinstance(c, float) else str(c) for c in cols])
        ax.set_yticks(range(len(lines)), [f"{c:g}" if isinstance(c, float) else str(c) for c in lines])
        for i, row in enumerate(grid):
            for j, v in enumerate(row):
                if not math.isnan(v):
                    ax.text(j, i, f"{v:.3g}", ha="center", va="center", color="w", fontsize=8)
        fig.colorbar(image, ax=ax, label=label)
        ax.set_xlabel(x_label)
        ax.set_ylabel(quantity(y)[0])
    ax.set_title(f"{label} ({len(rows)} cases" + (f"; {skipped} failed or not run" if skipped else "") + ")")
    out = Path(out or f"{metric}_vs_{x}.png")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out
