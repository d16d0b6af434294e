"""Time histories of a closed-loop flight (:class:`acs.verify.result.SimulationResult`):
attitude error, rate error, modal coordinates, commanded/applied torque, wheel momentum."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from acs.plotting._common import new_figure
from acs.verify.result import SimulationResult

DEG = 180.0 / np.pi


def _cols(res: SimulationResult, pred) -> list[str]:  # noqa: ANN001
    return [n for n in res.names if pred(n)]


def _modal(name: str) -> bool:
    head, _, idx = name.rpartition("_q")
    return bool(head) and idx.isdigit()


def _stepinfo(res: SimulationResult) -> str:
    """``stepinfo`` of a manoeuvre (acs.verify.metrics), for the title ("" for a hold)."""
    m = res.metrics
    if m.overshoot is None:
        return ""

    def s(v: float | None) -> str:
        return "–" if v is None else f"{v:.3g} s"

    return (
        f"\nrise {s(m.rise_time)}, settling {s(m.settling_time)}, "
        f"overshoot {100 * m.overshoot:.3g} %, peak at {s(m.peak_time)}"
    )


def plot_flight(res: SimulationResult, *, max_modes: int = 6) -> Figure:
    """One column of panels sharing the time axis: attitude error (deg) with the pointing
    error norm, rate error (deg/s), the ``max_modes`` modal coordinates of largest peak,
    body torque (commanded dashed, applied solid) and wheel momentum (if any), with the
    saturation intervals shaded."""
    t = res.t
    wheels = _cols(res, lambda n: n.startswith("wheel") and n.endswith("_h"))
    rows = 4 + bool(wheels)
    fig = new_figure((7.5, 2.0 * rows + 0.6))
    axs = list(np.atleast_1d(fig.subplots(rows, 1, sharex=True)))
    a = axs[0]
    for k, ax in enumerate("xyz"):
        a.plot(t, res.column(f"theta_{ax}") * DEG, lw=0.9, color=f"C{k}", label=f"θ_{ax}")
    a.plot(t, res.column("pointing_error") * DEG, lw=0.9, color="k", ls=":", label="|error|")
    a.set_ylabel("attitude error (deg)")
    a.set_title(f"{res.controller} — scenario {res.scenario}" + _stepinfo(res))
    m = res.metrics
    if m.settling_time is not None and m.settle_band:
        for ax_ in axs:
            ax_.axvline(m.manoeuvre_start + m.settling_time, color="k", lw=0.7, ls="-.")
        a.plot([], [], color="k", lw=0.7, ls="-.", label="settled")
    a.legend(fontsize=7, ncol=5)
    a = axs[1]
    for k, ax in enumerate("xyz"):
        a.plot(t, res.column(f"omega_err_{ax}") * DEG, lw=0.9, color=f"C{k}", label=f"ω_{ax}")
    a.set_ylabel("rate error (deg/s)")
    a.legend(fontsize=7, ncol=3)
    a = axs[2]
    modal = _cols(res, _modal)
    if modal:
        peaks = [float(np.max(np.abs(res.column(n)))) for n in modal]
        for i in np.argsort(peaks)[::-1][:max_modes]:
            a.plot(t, res.column(modal[i]), lw=0.8, label=modal[i])
        a.legend(fontsize=7, ncol=3)
    a.set_ylabel("modal coord. (kg^½ m)")
    a = axs[3]
    for k, ax in enumerate("xyz"):
        a.plot(t, res.column(f"T_cmd_{ax}"), lw=0.8, ls="--", color=f"C{k}")
        a.plot(t, res.column(f"T_act_{ax}"), lw=0.9, color=f"C{k}", label=f"T_{ax}")
    a.set_ylabel("torque (N m)")
    a.legend(fontsize=7, ncol=3, title="applied (solid), commanded (dashed)", title_fontsize=7)
    if wheels:
        a = axs[4]
        for n in wheels:
            a.plot(t, res.column(n), lw=0.9, label=n)
        a.set_ylabel("wheel momentum (N m s)")
        a.legend(fontsize=7, ncol=4)
    for flag, colour in (("torque_saturated", "red"), ("momentum_saturated", "orange")):
        if flag in res.names:
            on = res.column(flag) > 0.5
            if on.any():
                for ax_ in axs:
                    ax_.fill_between(
                        t,
                        0,
                        1,
                        where=on,
                        color=colour,
                        alpha=0.15,
                        transform=ax_.get_xaxis_transform(),
                    )
    for ax_ in axs:
        ax_.grid(True, lw=0.3)
    axs[-1].set_xlabel("time (s)")
    return fig


__all__ = ["plot_flight"]
