"""Figures like Fig. 2 of the paper: states and controls of a closed loop against time (matplotlib, Agg)."""
from __future__ import annotations

#: Axis ranges of the panels of Fig. 2 (from the paper text): states (a-d), controls (e-h).
FIG2_RANGES = {1: ((-2, 8), (-4, 6)), 2: ((-5, 20), (-2, 2)), 3: ((-4, 4), (-2, 2)), 4: ((-4, 4), (-2, 2))}


def plot_closed_loop(cl, path: str, title: str = "", sim: int | None = None, t_max: float = 10.0) -> None:
    """Two panels (states, held controls) over ``[0, t_max]`` s, the paper's axis ranges when ``sim`` is given.

    The states are drawn between samples too (each held move is evaluated at 20 points, exactly).
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from liealg.nmpc import flow_float

    Te = cl.settings.Te
    ts, xs = [], []
    for k, (v, w) in enumerate(cl.u):
        for m in range(20):
            t = m * Te / 20
            ts.append(k * Te + t)
            xs.append(flow_float(cl.x[k], v, w, t))
    ts.append(len(cl.u) * Te)
    xs.append(cl.x[-1])
    ts = np.array(ts)
    xs = np.array(xs)
    keep = ts <= t_max + 1e-12
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6, 6), sharex=True)
    for i in range(xs.shape[1]):
        ax1.plot(ts[keep], xs[keep, i], label=f"x{i + 1}")
    ax1.set_ylabel("states")
    ax1.legend(loc="upper right", fontsize=8, ncol=5)
    tu = np.arange(len(cl.u) + 1) * Te
    uu = np.vstack([cl.u, cl.u[-1:]])
    k = tu <= t_max + 1e-12
    ax2.step(tu[k], uu[k, 0], where="post", label="v")
    ax2.step(tu[k], uu[k, 1], where="post", label="w")
    ax2.set_ylabel("controls")
    ax2.set_xlabel("Time (s)")
    ax2.legend(loc="upper right", fontsize=8)
    ax2.set_xlim(0, t_max)
    if sim in FIG2_RANGES:
        (xlo, xhi), (ulo, uhi) = FIG2_RANGES[sim]
        lo, hi = xs[keep].min(), xs[keep].max()
        ax1.set_ylim(min(xlo, lo * 1.05), max(xhi, hi * 1.05))
        ax1.axhspan(xlo, xhi, color="0.92", zorder=0, label="_paper range")
        ulo2, uhi2 = uu[k].min(), uu[k].max()
        ax2.set_ylim(min(ulo, ulo2 * 1.05), max(uhi, uhi2 * 1.05))
        ax2.axhspan(ulo, uhi, color="0.92", zorder=0)
        ax1.set_title((title + "; " if title else "") + "grey band: the paper's axis range", fontsize=9)
    elif title:
        ax1.set_title(title, fontsize=9)
    if cl.settings.x_max is not None:
        for sgn in (-1, 1):
            ax1.axhline(sgn * float(cl.settings.x_max_vector().max()), color="k", lw=0.6, ls="--")
    if cl.settings.u_max is not None:
        for sgn in (-1, 1):
            ax2.axhline(sgn * float(max(cl.settings.u_max)), color="k", lw=0.6, ls="--")
    fig.tight_layout()
    import os

    fig.savefig(path, dpi=110, format=os.path.splitext(path)[1].lstrip(".").lower() or "png")
    plt.close(fig)
