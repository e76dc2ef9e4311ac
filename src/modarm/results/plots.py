"""Figures of a run (matplotlib, Agg backend, files only).

* :func:`plot_tracking`: the paper's Fig. 3 / Fig. 4 style: desired trajectory
  dotted, actual solid, one panel per joint.
* :func:`plot_error`: |e_i0| = |q_i - y_ir| per joint on a logarithmic axis.
* :func:`plot_torque`: commanded torque per joint, the whole run and [5, T] s.
* :func:`plot_learned`: what the fuzzy systems learned, f_hat_i and g_hat_i
  against the true f_i and g_i of the decomposition (eq. 5) along the run, with a
  caption saying why they barely move (:data:`LEARNED_CAPTION`).
* :func:`plot_attenuation`: measured L2 gain from w to e against rho.
* :func:`event_markers`: the run's events (payload, wrench pulse, friction change) as
  vertical markers; drawn by the tracking, error and torque figures.

Every figure title is ``figure_title(configuration, controller, what)``; legends sit
outside the axes so that they never cover data; joint indices and units are math text.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from modarm.results.result import WINDOW, SimulationResult

CONFIG_TITLES = {"paper_a": "Configuration a", "paper_b": "Configuration b"}
CONTROLLER_TITLES = {
    "fuzzy": "decentralized adaptive fuzzy",
    "pd_paper": "PD, paper gains",
    "pd_fair": "PD, fair gains",
    "ct_paper": "computed torque, paper gains",
    "ct_fair": "computed torque, fair gains",
}

LEARNED_CAPTION = (
    "The estimates barely adapt in 20 s: theta starts at ones and the adaptation gains "
    "(eta_f = 5, eta_g = 0.05) move it little, so g_hat stays near 1 while the true g_i is "
    "several times larger (1.6 to 9 on the paper's configurations). The tracking is done by "
    "the high-gain term u_a = -s/r "
    "(1/r = 200 for r = 2 rho^2 = 0.005) and the switching term sgn(s) p_hat, not by "
    "f_hat and g_hat."
)
"""Caption of ``fig_learned.png`` (also in docs/guide/reproducing.md)."""


def figure_title(config: str, controller: str, what: str) -> str:
    """'Configuration a, decentralized adaptive fuzzy: <what>' (unknown names as given)."""
    return (
        f"{CONFIG_TITLES.get(config, config)}, {CONTROLLER_TITLES.get(controller, controller)}: "
        f"{what}"
    )


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _panels(rows: int, cols: int = 1, width: float = 7.5, sharex: str | bool = True):
    plt = _plt()
    fig, axes = plt.subplots(
        rows, cols, figsize=(width, 2.1 * rows + 0.6), sharex=sharex, squeeze=False
    )
    return plt, fig, axes


def _legend_outside(ax) -> None:
    """Legend to the right of the axes (never over the data)."""
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8, frameon=False)


def _save(plt, fig, path: str | Path, title: str, caption: str = "") -> Path:
    fig.suptitle(title, fontsize=10)
    bottom = 0.0
    if caption:
        import textwrap

        text = "\n".join(textwrap.wrap(caption, 110))
        lines = text.count("\n") + 1
        bottom = (0.16 * lines + 0.2) / fig.get_size_inches()[1]
        fig.text(0.01, 0.01, text, fontsize=7.5, va="bottom", ha="left")
    fig.tight_layout(rect=(0.0, bottom, 1.0, 1.0))
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    from modarm.util.atomic import write_figure

    try:
        write_figure(out, fig)
    finally:
        plt.close(fig)
    return out


def _math(template: str, i: int) -> str:
    """Math text with the joint index: every '#' in ``template`` becomes i + 1."""
    return template.replace("#", str(i + 1))


EVENT_COLORS = {"payload": "tab:red", "wrench": "tab:purple", "friction": "tab:green"}
"""Marker colour of each run event kind (:mod:`modarm.tasks.events`)."""


def event_markers(ax, result: SimulationResult, *, label: bool = False) -> int:
    """Draw the run's events (``record["events"]``) on ``ax``: a dashed vertical line at
    each event's time (a shaded band over a wrench pulse), labelled on the first panel.
    Returns the number drawn."""
    events = result.record.get("events") if isinstance(result.record, dict) else None
    if not events:
        return 0
    for ev in events:
        kind = ev.get("kind", "event")
        t0 = float(ev.get("applied_time", ev.get("time", 0.0)))
        color = EVENT_COLORS.get(kind, "0.4")
        text = _event_label(ev)
        if kind == "wrench":
            t1 = float(ev.get("applied_end", t0 + float(ev.get("duration", 0.0))))
            ax.axvspan(t0, t1, color=color, alpha=0.25, lw=0, label=text if label else None)
        else:
            ax.axvline(t0, color=color, ls="--", lw=0.9, label=text if label else None)
    return len(events)


def _event_label(ev: dict) -> str:
    kind = ev.get("kind", "event")
    t = float(ev.get("applied_time", ev.get("time", 0.0)))
    if kind == "payload":
        return f"payload {ev.get('mass', 0):g} kg at {t:g} s"
    if kind == "wrench":
        return f"wrench pulse at {t:g} s"
    if kind == "friction":
        return f"friction change at {t:g} s"
    return f"{kind} at {t:g} s"


def plot_tracking(result: SimulationResult, path: str | Path, title: str = "") -> Path:
    """Desired (dotted) and actual (solid) joint positions, one panel per joint."""
    plt, fig, axes = _panels(result.n)
    for i, ax in enumerate(axes[:, 0]):
        ax.plot(result.t, result.y[:, i], ":", color="k", label=_math("desired $y_{#r}$", i))
        ax.plot(
            result.t,
            result.q[:, i],
            "-",
            color="tab:blue",
            lw=1.0,
            label=_math("actual $q_{#}$", i),
        )
        ax.set_ylabel(_math("$q_{#}$ [rad]", i))
        event_markers(ax, result, label=i == 0)
        _legend_outside(ax)
    axes[-1, 0].set_xlabel("$t$ [s]")
    return _save(plt, fig, path, title or "Tracking performance")


def plot_error(result: SimulationResult, path: str | Path, title: str = "") -> Path:
    """|e_i0| = |q_i - y_ir| per joint on a logarithmic axis (both the transient and the
    steady state are visible)."""
    plt, fig, axes = _panels(result.n)
    tiny = np.finfo(float).tiny
    for i, ax in enumerate(axes[:, 0]):
        ax.semilogy(result.t, np.maximum(np.abs(result.e[:, i]), tiny), lw=0.6)
        if event_markers(ax, result, label=i == 0) and i == 0:
            _legend_outside(ax)
        ax.set_ylabel(_math("$|e_{#}| = |q_{#} - y_{#r}|$ [rad]", i), fontsize=9)
        ax.grid(alpha=0.3, which="both")
    axes[-1, 0].set_xlabel("$t$ [s]")
    return _save(plt, fig, path, title or "Tracking error (log scale)")


def plot_torque(
    result: SimulationResult, path: str | Path, title: str = "", window: tuple = WINDOW
) -> Path:
    """Commanded torque per joint: the whole run (left) and ``window`` [s] (right), where
    the steady-state torque and its chattering are visible."""
    plt, fig, axes = _panels(result.n, 2, width=10.0, sharex="col")
    sel = (result.t >= window[0]) & (result.t <= window[1])
    for i in range(result.n):
        left, right = axes[i, 0], axes[i, 1]
        left.plot(result.t, result.tau[:, i], lw=0.6)
        event_markers(left, result)
        left.set_ylabel(_math("$u_{#}$ [N$\\cdot$m]", i))
        left.grid(alpha=0.3)
        if np.any(sel):
            right.plot(result.t[sel], result.tau[sel, i], lw=0.4, color="tab:orange")
        right.grid(alpha=0.3)
        if i == 0:
            left.set_title("whole run", fontsize=9)
            right.set_title(f"$t \\in [{window[0]:g}, {window[1]:g}]$ s", fontsize=9)
    axes[-1, 0].set_xlabel("$t$ [s]")
    axes[-1, 1].set_xlabel("$t$ [s]")
    return _save(plt, fig, path, title or "Joint torque")


def plot_learned(
    result: SimulationResult,
    controller,
    decomposition,
    path: str | Path,
    title: str = "",
    caption: str = LEARNED_CAPTION,
) -> Path:
    """f_hat_i, g_hat_i (solid) and the true f_i, g_i (dashed) along the run.

    Args:
        controller: the :class:`~modarm.control.DecentralizedController` of the run.
        decomposition: :class:`modarm.decomposition.Decomposition` of the plant.
        caption: text under the figure.
    """
    idx = np.clip(np.searchsorted(result.t, result.t_z), 0, result.t.size - 1)
    q, qd = result.q[idx], result.qd[idx]
    f_hat, g_hat = controller.fuzzy_estimates(q, qd, result.z)
    plt, fig, axes = _panels(2 * result.n, width=8.5)
    axes = axes[:, 0]
    for i, sub in enumerate(decomposition.subsystems):
        af, ag = axes[2 * i], axes[2 * i + 1]
        af.plot(
            result.t_z,
            sub.f(q[:, i], qd[:, i]),
            "--",
            color="k",
            lw=0.8,
            label=_math("true $f_{#}$", i),
        )
        af.plot(result.t_z, f_hat[:, i], color="tab:red", lw=1.0, label=_math("$\\hat f_{#}$", i))
        af.set_ylabel(_math("$f_{#}$ [rad/s$^2$]", i))
        ag.plot(result.t_z, sub.g(q[:, i]), "--", color="k", lw=0.8, label=_math("true $g_{#}$", i))
        ag.plot(result.t_z, g_hat[:, i], color="tab:green", lw=1.0, label=_math("$\\hat g_{#}$", i))
        ag.set_ylabel(_math("$g_{#}$ [1/(kg$\\cdot$m$^2$)]", i))
        _legend_outside(af)
        _legend_outside(ag)
    axes[-1].set_xlabel("$t$ [s]")
    return _save(plt, fig, path, title or "What the fuzzy systems learned", caption)


def plot_attenuation(data: dict, path: str | Path, title: str = "") -> Path:
    """Measured L2 gain |e|_Q / |w| against rho (log-log), one line per configuration and
    window, with the bound gain = rho.

    Args:
        data: the ``attenuation.json`` content (:func:`modarm.studies.attenuation.summary`).
    """
    plt = _plt()
    fig, ax = plt.subplots(figsize=(7.5, 4.2))
    pts = [p for p in data["points"] if p["status"] == "ok"]
    rhos = sorted({p["rho"] for p in data["points"]})
    styles = {0: "-", 5: "--", 10: ":"}
    markers = {"paper_a": "o", "paper_b": "s"}
    colors = {"paper_a": "tab:blue", "paper_b": "tab:red"}
    for config in sorted({p["config"] for p in pts}):
        cp = sorted((p for p in pts if p["config"] == config), key=lambda p: p["rho"])
        starts = sorted({w["t0"] for p in cp for w in p["windows"]})
        for t0 in starts:
            xs, ys = [], []
            for p in cp:
                w = next((w for w in p["windows"] if abs(w["t0"] - t0) < 1e-9), None)
                if w is not None:
                    xs.append(p["rho"])
                    ys.append(w["gain"])
            exp = data["configs"].get(config, {}).get(f"{t0:g}", {}).get("exponent")
            label = f"{CONFIG_TITLES.get(config, config)}, $[{t0:g}, T]$"
            if exp is not None:
                label += f", slope {exp:.2f}"
            ax.loglog(
                xs,
                ys,
                styles.get(int(t0), "-."),
                marker=markers.get(config, "^"),
                color=colors.get(config),
                label=label,
            )
    if rhos:
        ax.loglog(rhos, rhos, color="k", lw=1.0, label="bound: gain $= \\rho$")
    if rhos:
        from matplotlib.ticker import NullFormatter

        ax.set_xticks(rhos, [f"{r:g}" for r in rhos])
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("attenuation level $\\rho$ ($r = 2\\rho^2$)")
    ax.set_ylabel("$\\|e\\|_Q / \\|w\\|_{L_2}$")
    ax.grid(alpha=0.3, which="both")
    _legend_outside(ax)
    return _save(
        plt,
        fig,
        path,
        title
        or "Configurations a and b, decentralized adaptive fuzzy: measured L2 gain from w to e",
    )
