"""Figure 9's bars: normalised return per noise, mean and SE per suite and over the suites.

Drawn with matplotlib's object API (no pyplot state), one PNG.
"""

from __future__ import annotations

import math
from pathlib import Path

import pandas as pd
from matplotlib import colormaps
from matplotlib.figure import Figure

_COLUMNS = 4
# The label of the aggregate's last row, the mean over the suites' means.
OVER_SUITES = "over suites"


def plot_aggregate(aggregate: pd.DataFrame, noises: list[str], path: Path) -> None:
    """One panel per row of the aggregate (each suite, then over suites): bars of mean ± SE.

    :param aggregate: the second result of `report.suites.suite_aggregate` (columns count,
        `<noise>`, `<noise> se` and `<noise> n`)
    :param noises: the noise order (the colours of the report's other figures: tab10 in order)
    :param path: the PNG to write
    """
    cmap = colormaps["tab10"]
    colors = [cmap(i % 10) for i in range(len(noises))]
    count = max(len(aggregate), 1)
    cols = min(_COLUMNS, count)
    rows = math.ceil(count / cols)
    figure = Figure(figsize=(4.2 * cols, 3.2 * rows))
    axes = figure.subplots(rows, cols, squeeze=False)
    for axis in axes.flat[len(aggregate) :]:
        axis.set_visible(False)
    for axis, (name, row) in zip(axes.flat, aggregate.iterrows(), strict=False):
        present = [i for i, n in enumerate(noises) if row[f"{n} n"] > 0]
        means = [row[noises[i]] for i in present]
        # A single task (or suite) has no SE: no error bar rather than a spurious 0.
        errors = [row[f"{noises[i]} se"] if row[f"{noises[i]} n"] > 1 else 0.0 for i in present]
        labels, shades = [noises[i] for i in present], [colors[i] for i in present]
        axis.bar(labels, means, yerr=errors, color=shades, capsize=3)
        axis.set_ylim(0, 1.1)
        count = int(row["count"])
        unit = ("suite" if name == OVER_SUITES else "task") + ("s" if count != 1 else "")
        axis.set_title(f"{name} ({count} {unit})", fontsize=9)
        axis.set_ylabel("normalised return, mean ± SE")
        axis.tick_params(axis="x", labelrotation=30, labelsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=110)
