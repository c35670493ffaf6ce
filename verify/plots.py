"""Figures like Fig. 2 of the paper: states and controls of a closed loop against time (matplotlib, Agg)."""

from __future__ import annotations

#: Axis ranges of the panels of Fig. 2 (from the paper text): states (a-d), controls (e-h).
FIG2_RANGES = {1: ((-2, 8), (-4, 6)), 2: ((-5, 20), (-2, 2)), 3: ((-4, 4), (-2, 2)), 4: ((-4, 4), (-2, 2))}


def plot_closed_loop(cl, path: str, title: str = "", sim: int | None = None, t_max: float = 10.0) -> None:
    """Two panels (states, held controls) over ``[0, t_max]`` s, like the paper's Fig. 2.

    The states are drawn between samples too (each held move is evaluated at 20 points, exactly).
    The bounds of the problem are dashed lines; with ``sim`` given, the paper's axis ranges of
    Fig. 2 are dotted lines (they bound what the paper's curves did); the legend names both.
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
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
    for i in range(xs.shape[1]):
        ax1.plot(ts[keep], xs[keep, i], label=f"$x_{i + 1}$")
    tu = np.arange(len(cl.u) + 1) * Te
    uu = np.vstack([cl.u, cl.u[-1:]])
    k = tu <= t_max + 1e-12
    ax2.step(tu[k], uu[k, 0], where="post", label="$v$")
    ax2.step(tu[k], uu[k, 1], where="post", label="$w$")
    # the bounds of the problem (drawn where they bind the controller) and the paper's axis ranges
    x_bound = float(cl.settings.x_max_vector().max()) if cl.settings.x_max is not None else None
    u_bound = float(max(cl.settings.u_max)) if cl.settings.u_max is not None else None
    x_range, u_range = FIG2_RANGES.get(sim, (None, None))
    for ax, bound, name, paper in ((ax1, x_bound, "|x_i|", x_range), (ax2, u_bound, "|v|, |w|", u_range)):
        if bound is not None:
            for sgn in (-1, 1):
                ax.axhline(
                    sgn * bound,
                    color="k",
                    lw=0.9,
                    ls="--",
                    label=f"bound ${name} \\leq {bound:g}$" if sgn > 0 else None,
                )
        if paper is not None:
            for j, edge in enumerate(paper):
                ax.axhline(
                    edge,
                    color="0.45",
                    lw=0.9,
                    ls=":",
                    label=f"paper's axis range [{paper[0]:g}, {paper[1]:g}]" if j == 0 else None,
                )
    # fit the axes to what is drawn: the data, the bounds and the paper's range, with a margin
    for ax, values, extra in ((ax1, xs[keep], [x_bound, x_range]), (ax2, uu[k], [u_bound, u_range])):
        lo, hi = float(np.min(values)), float(np.max(values))
        for e in extra:
            if e is None:
                continue
            edges = (-e, e) if isinstance(e, float) else e
            lo, hi = min(lo, *edges), max(hi, *edges)
        pad = 0.06 * (hi - lo or 1.0)
        ax.set_ylim(lo - pad, hi + pad)
    _finish(fig, ax1, ax2, "controls", t_max, title, path)


def _finish(fig, ax1, ax2, input_label: str, t_max: float, title: str, path: str) -> None:
    """Labels, legends, title, and the file (its format from the extension)."""
    import os

    import matplotlib.pyplot as plt

    ax1.set_ylabel("states")
    ax2.set_ylabel(input_label)
    ax2.set_xlabel("time (s)")
    ax2.set_xlim(0, t_max)
    ax1.legend(loc="upper right", fontsize=7, ncol=3, framealpha=0.9)
    ax2.legend(loc="upper right", fontsize=7, ncol=2, framealpha=0.9)
    if title:
        ax1.set_title(title, fontsize=9)
    fig.tight_layout()
    from .paths import replacing

    with replacing(path, "--plot") as tmp:  # written completely or not at all
        fig.savefig(tmp, dpi=110, format=os.path.splitext(path)[1].lstrip(".").lower() or "png")
    plt.close(fig)


_GREEK = {
    "alpha",
    "beta",
    "gamma",
    "delta",
    "epsilon",
    "zeta",
    "eta",
    "theta",
    "iota",
    "kappa",
    "lambda",
    "mu",
    "nu",
    "xi",
    "pi",
    "rho",
    "sigma",
    "tau",
    "upsilon",
    "phi",
    "chi",
    "psi",
    "omega",
}


def _tex_name(name: str) -> str:
    """A state name in math mode: Greek letters as such, a trailing number as a subscript (theta0 -> theta_0)."""
    import re

    m = re.fullmatch(r"([A-Za-z]+?)_?(\d*)", name)
    if not m:
        return "\\mathrm{" + name.replace("_", "\\_") + "}"
    base, sub = m.groups()
    base = "\\" + base if base in _GREEK else base
    return base + (f"_{{{sub}}}" if sub else "")


def plot_model_loop(cl, path: str, names, title: str = "", points: int = 16) -> None:
    """States and held moves of a closed loop on a user's model (``cl.model``), over the whole run.

    The states between samples are the model's flow of the applied moves at ``points`` points a
    period; each finite state bound is a dashed line in its state's colour, named in the legend.
    """
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    from liealg.nmpc.model_problem import with_period

    Te = cl.settings.Te
    fine = with_period(cl.model, Te / points)
    ts, xs = [0.0], [cl.x[0]]
    for k, u in enumerate(cl.u):
        X = fine.predict(cl.x[k], np.repeat(np.asarray(u)[None, :], points, axis=0))
        ts += [k * Te + (j + 1) * Te / points for j in range(points)]
        xs += list(X)
    ts, xs = np.array(ts), np.array(xs)
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(6.4, 6.4), sharex=True)
    xm = cl.settings.x_max_vector()
    for i, name in enumerate(names):
        tex = _tex_name(name)
        (line,) = ax1.plot(ts, xs[:, i], label=f"${tex}$")
        if xm is not None and np.isfinite(xm[i]):
            for sgn in (-1, 1):
                ax1.axhline(
                    sgn * xm[i],
                    color=line.get_color(),
                    lw=0.9,
                    ls="--",
                    label=f"bound $|{tex}| \\leq {xm[i]:g}$" if sgn > 0 else None,
                )
    tu = np.arange(len(cl.u) + 1) * Te
    uu = np.vstack([cl.u, cl.u[-1:]])
    for i in range(uu.shape[1]):
        ax2.step(tu, uu[:, i], where="post", label=f"$u_{i + 1}$")
    if cl.settings.u_max is not None:
        for i, b in enumerate(cl.settings.u_max):
            ax2.axhline(b, color="k", lw=0.9, ls="--", label=f"bound $|u_{i + 1}| \\leq {b:g}$")
            ax2.axhline(-b, color="k", lw=0.9, ls="--")
    _finish(fig, ax1, ax2, "moves (held inputs)", tu[-1], title, path)
