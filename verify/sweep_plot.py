"""The sweep figure: steps to reach the threshold by initial state and Nc (matplotlib, Agg).

Two layouts, chosen by the states of the sweep:

* a grid over two coordinates (``--x0-grid "x4=..,x5=.."`` alone): one map per Nc, a cell per initial
  state, coloured by the steps to reach (white with a cross: not reached within the run);
* any other set of states: initial states along x (sorted by ``||x0||``, labelled by their index in
  the table), the steps to reach on y, one marker series per Nc; not reached is drawn on the top line.

Extra axes (several alpha, u_max or x_max) get one row of panels each.
"""

from __future__ import annotations

import math
import os


def _combo_label(key) -> str:
    alpha, um, xm = key
    parts = [f"α = {alpha:g}"]
    parts.append(
        "no bound on u"
        if um is None
        else f"|v|,|w| ≤ {um[0]:g}"
        if um[0] == um[1]
        else f"|v| ≤ {um[0]:g}, |w| ≤ {um[1]:g}"
    )
    parts.append("no state bound" if xm is None else f"|x_i| ≤ {xm:g}")
    return ", ".join(parts)


def _order(key):
    alpha, um, xm = key
    return (alpha, um is not None, um or (), xm is not None, xm or 0.0)


def _groups(rows):
    combos: dict = {}
    for r in rows:
        key = (r["alpha"], tuple(r["u_max"]) if r["u_max"] is not None else None, r["x_max"])
        combos.setdefault(key, []).append(r)
    return combos


def plot_sweep(table: dict, path: str) -> None:
    """Draw the figure of a sweep table (the JSON of ``python -m verify sweep``) into ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = table["rows"]
    ncs = sorted({r["nc"] for r in rows})
    combos = _groups(rows)
    states = table["grid"]["states"]
    grid = states.get("grid")
    two_d = grid is not None and len(grid["axes"]) == 2 and grid["count"] == table["grid"]["count"]
    title = (
        f"Simulation {table['sim']}: steps until ||x|| stays below {table['reach']:g} "
        f"({table['steps']} steps per run, engine {table['engine']})"
    )
    if two_d:
        fig = _maps(plt, table, rows, ncs, combos, grid)
    else:
        fig = _strips(plt, table, rows, ncs, combos)
    fig.suptitle(title, fontsize=10)
    from .paths import replacing

    with replacing(path, "--plot") as tmp:  # written completely or not at all
        fig.savefig(tmp, dpi=110, format=os.path.splitext(path)[1].lstrip(".").lower() or "png")
    plt.close(fig)


def _strips(plt, table, rows, ncs, combos):
    import numpy as np

    steps = table["steps"]
    count = table["grid"]["count"]
    x0 = {r["state"]: r["x0"] for r in rows}
    order = sorted(x0, key=lambda k: (math.fsum(v * v for v in x0[k]), k))
    position = {k: i for i, k in enumerate(order)}
    fig, axes = plt.subplots(
        len(combos),
        1,
        figsize=(max(6.0, min(14.0, 2.5 + 0.28 * count)), 3.2 * len(combos) + 0.4),
        squeeze=False,
        layout="constrained",
    )
    markers = "osD^vP*X"
    width = 0.6
    for ax, (key, group) in zip(axes[:, 0], sorted(combos.items(), key=lambda kv: _order(kv[0]))):
        for j, nc in enumerate(ncs):
            shift = (j - (len(ncs) - 1) / 2) * width / max(len(ncs), 1)
            pts = [(position[r["state"]] + shift, r["steps_to_reach"]) for r in group if r["nc"] == nc]
            ok = [(x, y) for x, y in pts if y is not None]
            bad = [x for x, y in pts if y is None]
            line = ax.plot(
                [p[0] for p in ok],
                [p[1] for p in ok],
                markers[j % len(markers)],
                ms=5,
                ls="none",
                label=f"Nc = {nc} ({len(ok)}/{len(pts)} reached)",
            )[0]
            if bad:
                ax.plot(bad, [steps + 1] * len(bad), "x", color=line.get_color(), ms=6, ls="none")
        ax.axhline(steps + 0.5, color="0.6", lw=0.6)
        from matplotlib.ticker import MaxNLocator

        yticks = [int(v) for v in MaxNLocator(nbins=6, integer=True).tick_values(0, steps) if 0 <= v <= steps]
        ax.set_yticks(yticks + [steps + 1])
        ax.set_yticklabels([str(v) for v in yticks] + ["not reached"], fontsize=8)
        ax.set_ylim(-0.5, steps + 1.6)
        ax.set_ylabel("steps to reach")
        ax.set_title(_combo_label(key), fontsize=9)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, borderaxespad=0)
        ticks = np.arange(len(order))
        ax.set_xticks(ticks)
        ax.set_xticklabels([str(k) for k in order], fontsize=7 if count <= 40 else 5, rotation=0 if count <= 40 else 90)
        ax.set_xlim(-0.7, len(order) - 0.3)
        ax.grid(axis="y", color="0.9")
    axes[-1, 0].set_xlabel("initial state (index in the table), sorted by ||x0||")
    return fig


def _maps(plt, table, rows, ncs, combos, grid):
    import numpy as np

    (name_a, values_a), (name_b, values_b) = list(grid["axes"].items())
    first = grid["first"]
    steps = table["steps"]
    # at most 3 panels a row, so that the figure reads at a page's width (about 7.5 in)
    cols = min(len(ncs), 3)
    per = -(-len(ncs) // cols)  # rows of panels per combination
    fig, axes = plt.subplots(
        len(combos) * per,
        cols,
        figsize=(2.3 * cols + 0.9, 2.3 * len(combos) * per + 0.5),
        squeeze=False,
        layout="constrained",
    )
    for i in range(len(combos)):  # the empty places of a last, shorter row
        for j in range(len(ncs), per * cols):
            axes[i * per + j // cols, j % cols].set_visible(False)
    cmap = plt.get_cmap("viridis").with_extremes(bad="white")
    image = None
    for i, (key, group) in enumerate(sorted(combos.items(), key=lambda kv: _order(kv[0]))):
        for j, nc in enumerate(ncs):
            ax = axes[i * per + j // cols, j % cols]
            data = np.full((len(values_a), len(values_b)), np.nan)
            for r in group:
                if r["nc"] != nc:
                    continue
                k = r["state"] - first
                a, b = divmod(k, len(values_b))
                if r["steps_to_reach"] is not None:
                    data[a, b] = r["steps_to_reach"]
            da = (values_a[1] - values_a[0]) if len(values_a) > 1 else 1.0
            db = (values_b[1] - values_b[0]) if len(values_b) > 1 else 1.0
            extent = (values_b[0] - db / 2, values_b[-1] + db / 2, values_a[0] - da / 2, values_a[-1] + da / 2)
            image = ax.imshow(
                np.ma.masked_invalid(data),
                origin="lower",
                extent=extent,
                aspect="auto",
                cmap=cmap,
                vmin=0,
                vmax=steps,
                interpolation="nearest",
            )
            if data.size <= 144:
                for (a, b), value in np.ndenumerate(data):
                    if not np.isnan(value):
                        ax.text(
                            values_b[b],
                            values_a[a],
                            f"{value:g}",
                            ha="center",
                            va="center",
                            fontsize=7,
                            color="white" if value < 0.6 * steps else "black",
                        )
            miss = np.argwhere(np.isnan(data))
            if len(miss):
                ax.plot([values_b[b] for _, b in miss], [values_a[a] for a, _ in miss], "x", color="0.3", ms=5)
            ax.set_title(f"Nc = {nc}" + (f"; {_combo_label(key)}" if len(combos) > 1 else ""), fontsize=9)
            ax.set_xlabel(name_b)
            if j % cols == 0:
                ax.set_ylabel(name_a)
    cbar = fig.colorbar(image, ax=axes.ravel().tolist(), shrink=0.85)
    cbar.set_label("steps to reach (×: not reached)")
    return fig
