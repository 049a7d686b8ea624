"""Figures of ``mjland compare``: the paper's Fig. 3, the event/bound timelines, the baselines."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from mjland.config import load_toml
from mjland.results.trajectory import load_trajectory


def _plt():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _traj(runs_dir: Path, name: str) -> dict:
    return load_trajectory(runs_dir / name / "trajectory.npz")


def landing_figure(layout: dict, runs_dir: Path, path: Path) -> None:
    """Fig. 3: (a) flow vs reference, (b) vehicle and deck heights, (c) relative velocity.

    One column per sensor; ETAC solid, ETC dotted; one colour per initial condition.
    """
    plt = _plt()
    sensors = list(layout)
    fig, axes = plt.subplots(3, len(sensors), figsize=(7 * len(sensors), 10), squeeze=False, sharex="col")
    ics = sorted({(h0, v0) for runs in layout.values() for _, h0, v0, _ in runs})
    colours = {ic: plt.cm.tab10(i) for i, ic in enumerate(ics)}
    for col, sensor in enumerate(sensors):
        ax_x, ax_h, ax_v = axes[:, col]
        x_ref, deck = None, None
        for scheme, h0, v0, name in layout[sensor]:
            tr = _traj(runs_dir, name)
            if deck is None or len(tr["t_s"]) > len(deck["t_s"]):
                deck = tr  # the deck is the same in every run: draw it from the longest
            style = "-" if scheme == "etac" else ":"
            c = colours[(h0, v0)]
            label = f"{scheme.upper()} h0={h0:g} v0={v0:+g}"
            ax_x.plot(tr["t_s"], tr["x_true"], style, color=c, lw=1.2, label=label)
            ax_h.plot(tr["t_s"], tr["vehicle_z_m"], style, color=c, lw=1.2)
            ax_v.plot(tr["t_s"], tr["hdot_rel_mps"], style, color=c, lw=1.2)
            if x_ref is None:
                x_ref = load_toml(runs_dir / name / "config.toml").run.x_ref
        if deck is not None:
            ax_h.plot(deck["t_s"], deck["deck_z_m"], color="k", lw=1.5, label="deck")
        if x_ref is not None:
            ax_x.axhline(x_ref, color="k", ls="--", lw=1, label=f"x_ref = {x_ref:g}")
        ax_x.set_ylim(-1.0, 0.6)
        ax_x.set_title(f"{sensor} sensor: (a) optic flow x = hdot/h (true)")
        ax_x.set_ylabel("x (1/s)")
        ax_h.set_title("(b) heights: vehicle (coloured) and deck (black)")
        ax_h.set_ylabel("world z (m)")
        ax_v.set_title("(c) velocity relative to the deck")
        ax_v.set_ylabel("hdot (m/s)")
        ax_v.set_xlabel("time (s)")
        ax_x.legend(fontsize=7, ncol=2, loc="lower right")
        ax_h.legend(fontsize=8, loc="upper right")
        for ax in (ax_x, ax_h, ax_v):
            ax.grid(alpha=0.3)
    fig.suptitle("Landing on a heaving deck: ETAC (solid) vs ETC without adaptation (dotted)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def events_figure(table_layout: dict, runs_dir: Path, path: Path) -> None:
    """ETAC's event timelines and its errors against Theorem 1's bounds, with the noise beside them.

    The prediction-error panel states the bound ``sqrt(sigma/beta)`` against the measured
    noise (RMS of measured minus true flow), the fraction of steps inside the bound, and the
    sigma that would put the bound at the noise (``beta noise^2``).
    """
    plt = _plt()
    sensors = list(table_layout)
    fig, axes = plt.subplots(3, len(sensors), figsize=(7 * len(sensors), 9.5), squeeze=False, sharex="col")
    for col, sensor in enumerate(sensors):
        name = table_layout[sensor]["affine"]["columns"]["etac"]
        tr = _traj(runs_dir, name)
        trig = load_toml(runs_dir / name / "config.toml").triggers
        metrics = json.loads((runs_dir / name / "metrics.json").read_text())
        pred_bound = math.sqrt(trig.sigma / trig.beta)
        track_bound = pred_bound + math.sqrt(trig.gamma / (trig.alpha * trig.q_weight))
        t = tr["t_s"]
        ax_e, ax_p, ax_t = axes[:, col]
        for i, (key, label) in enumerate((("adapted", "adaptations applied"), ("solved", "MPC solves"))):
            on = t[tr[key] > 0.5]
            ax_e.vlines(on, i + 0.1, i + 0.9, lw=0.4, color=("tab:orange", "tab:blue")[i])
            ax_e.text(t[-1] if len(t) else 0, i + 0.5, f" {label}: {len(on)}", va="center", fontsize=8)
        ax_e.set_yticks([0.5, 1.5], ["adaptation", "control"])
        ax_e.set_title(f"{sensor} sensor, ETAC: when events fired (whole run)")
        ax_p.semilogy(t, np.abs(tr["prediction_error"]) + 1e-12, lw=0.8, label="|e| prediction error")
        ax_p.axhline(pred_bound, color="r", ls="--", label=f"bound sqrt(sigma/beta) = {pred_bound:.2g}")
        noise = metrics.get("theory_noise_rms")
        if noise:
            ax_p.axhline(noise, color="k", ls=":", label=f"measurement noise RMS = {noise:.2g}")
        inside = metrics.get("theory_prediction_error_within_bound_fraction_all_steps")
        sigma_at = metrics.get("theory_sigma_for_bound_at_noise")
        note = []
        if inside is not None:
            note.append(f"{100 * inside:.0f}% of steps inside the bound")
        if sigma_at is not None:
            note.append(f"sigma > {sigma_at:.2g} (here {trig.sigma:.2g}) would put it above the noise")
        ax_p.set_title("prediction error vs Theorem 1 bound\n" + "; ".join(note), fontsize=9)
        ax_p.legend(fontsize=8, loc="lower right")
        ax_t.semilogy(t, np.abs(tr["tracking_error"]) + 1e-12, lw=0.8, label="|x - x_ref|")
        ax_t.axhline(track_bound, color="r", ls="--", label=f"bound = {track_bound:.2g}")
        ax_t.set_title(
            "flow tracking error vs Theorem 1 bound (the bound is on the lifted error)", fontsize=9
        )
        ax_t.set_xlabel("time (s)")
        ax_t.legend(fontsize=8)
        for ax in (ax_p, ax_t):
            ax.grid(alpha=0.3, which="both")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


#: The baselines figure: what each curve is (scheme -> label, colour, width).
BASELINE_CURVES = {
    "etac": ("ETAC", "tab:blue", 1.6),
    "pi": ("PI, fixed gain", "tab:red", 1.0),
    "adaptive_pi": ("adaptive-gain PI (Ho et al.)", "tab:green", 1.0),
    "oracle_mpc": ("oracle MPC", "k", 1.0),
}


def baselines_figure(layout: dict, runs_dir: Path, path: Path) -> None:
    """x(t), h(t) (log scale) and u(t) of ETAC, the two PI laws and the oracle, one column per sensor.

    ``layout[sensor]`` maps a column (scheme) to its run. ETC's command chatters between its
    bounds near the deck and would hide the others: it has the fourth row to itself.
    """
    plt = _plt()
    sensors = list(layout)
    fig, axes = plt.subplots(4, len(sensors), figsize=(7 * len(sensors), 12), squeeze=False, sharex="col",
                             gridspec_kw={"height_ratios": [1.2, 1.2, 1.2, 0.8]})  # fmt: skip
    for col, sensor in enumerate(sensors):
        ax_x, ax_h, ax_u, ax_etc = axes[:, col]
        runs = layout[sensor]
        x_ref = None
        for scheme, (label, colour, lw) in BASELINE_CURVES.items():
            if scheme not in runs:
                continue
            tr = _traj(runs_dir, runs[scheme])
            t = tr["t_s"]
            ax_x.plot(t, tr["x_true"], color=colour, lw=lw, label=label)
            ax_h.semilogy(t, np.maximum(tr["h_m"], 1e-3), color=colour, lw=lw, label=label)
            ax_u.plot(t, tr["u_mps2"], color=colour, lw=0.7 * lw, alpha=0.85, label=label)
            if x_ref is None:
                x_ref = load_toml(runs_dir / runs[scheme] / "config.toml").run.x_ref
        if "etc" in runs:
            tr = _traj(runs_dir, runs["etc"])
            ax_etc.plot(tr["t_s"], tr["u_mps2"], color="tab:purple", lw=0.5, label="ETC (no adaptation)")
            ax_etc.legend(fontsize=8, loc="upper right")
        if x_ref is not None:
            ax_x.axhline(x_ref, color="grey", ls="--", lw=1, label=f"x_ref = {x_ref:g}")
        ax_x.set_ylim(-1.0, 0.6)
        ax_x.set_title(f"{sensor} sensor: optic flow x = hdot/h (true)")
        ax_x.set_ylabel("x (1/s)")
        ax_x.legend(fontsize=8, loc="lower right")
        ax_h.set_title("camera height above the deck h (log scale)")
        ax_h.set_ylabel("h (m)")
        ax_u.set_title("command u (vertical acceleration over hover)")
        ax_u.set_ylabel("u (m/s^2)")
        ax_etc.set_title("ETC's command, on its own (it chatters near the deck)")
        ax_etc.set_ylabel("u (m/s^2)")
        ax_etc.set_xlabel("time (s)")
        for ax in (ax_x, ax_h, ax_u, ax_etc):
            ax.grid(alpha=0.3, which="both")
    fig.suptitle("ETAC beside the baselines: the same start, deck and noise seed for each")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
