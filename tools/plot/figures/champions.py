"""The champions' re-simulated trajectories in 3-D (paper Fig. 7) and their
leader's against their followers' velocities (SM4)."""

import math

import numpy as np

from ..output import BLUE, DOUBLE_COLUMN_IN, RED
from ..schema import CHAMPIONS
from ..stats import histogram
from .base import HIST_BINS, Skip, legend_row

TRAJECTORY_HEADER = ("run", "champion", "t", "robot", "x", "y", "z", "is_leader", "crashed")
DRAW_HZ = 2.0


def champion_runs(ctx):
    runs = [r for p in ctx.panels for r in p.runs if r.champions]
    if not runs:
        raise Skip("no champions/*.csv yet (written when a run finishes)")
    return runs


def same_flight(run):
    s = run.summary or {}
    return "min_F" in s and "min_Y" in s and s["min_F"]["task_id"] == s["min_Y"]["task_id"]


def columns(champion):
    return {k: np.asarray(v) for k, v in champion.columns.items()}


def thinned_tracks(champion):
    """Per robot, in robot order: (robot, is_leader, t, x, y, z, crashed) at
    about DRAW_HZ (every k-th distinct sample time)."""
    c = columns(champion)
    times = np.unique(c["t"])
    dt = float(np.median(np.diff(times))) if times.size > 1 else 1.0
    keep = np.isin(c["t"], times[::max(1, int(round(1.0 / (DRAW_HZ * dt))))])
    tracks = []
    for robot in np.unique(c["robot"]).astype(int):
        sel = keep & (c["robot"] == robot)
        order = np.argsort(c["t"][sel], kind="stable")
        t, x, y, z = (c[k][sel][order] for k in ("t", "x", "y", "z"))
        tracks.append((robot, bool(np.any(c["is_leader"][sel] > 0)), t, x, y, z, c["crashed"][sel][order] > 0))
    return tracks


def _draw_tracks(ax, tracks):
    for _, lead, _, x, y, z, crashed in tracks:
        ax.plot(x, y, z, color=RED if lead else BLUE, lw=1.3 if lead else 0.5, alpha=1.0 if lead else 0.75,
                zorder=3 if lead else 2)
        if lead:
            ax.scatter(x[:1], y[:1], z[:1], marker="o", s=8, color=RED, depthshade=False)
        if crashed.any():
            ax.scatter(x[crashed], y[crashed], z[crashed], marker="x", s=6, color="black", linewidths=0.5,
                       depthshade=False)


def _axes_3d(ctx, ax, champion):
    c = columns(champion)
    ranges = [max(float(np.ptp(c[k])), 1.0) for k in ("x", "y", "z")]
    ax.set_box_aspect([max(v, 0.35 * max(ranges)) for v in ranges], zoom=1.25)
    ax.view_init(elev=24, azim=-65)
    for setter, label in ((ax.set_xlabel, "x (m)"), (ax.set_ylabel, "y (m)"), (ax.set_zlabel, "z (m)")):
        setter(label, labelpad=-6, fontsize=6)
    for axis, nb in ((ax.xaxis, 6), (ax.yaxis, 3), (ax.zaxis, 3)):
        axis.set_major_locator(ctx.mpl.ticker.MaxNLocator(nb))
    ax.tick_params(labelsize=5, pad=-3)


def _title(r, name):
    s = (r.summary or {}).get(name)
    score = "F = %.3g, P = %.3g, Υ = %.3g" % (s["F"], s["P"], s["Y"]) if s else ""
    same = " (the min-F flight)" if name == "min_Y" and same_flight(r) else ""
    who = r.label if r.label == r.trajectory else "%s (%s)" % (r.label, r.trajectory)
    return "%s: min %s%s\n%s" % (who, "F" if name == "min_F" else "Υ", same, score)


def _champion_axis(ctx, ax, r, name):
    """Draws one champion; returns its CSV rows."""
    ch = r.champions.get(name)
    if ch is None:
        ax.set_axis_off()
        ax.set_title("%s: no %s.csv" % (r.label, name))
        return []
    tracks = thinned_tracks(ch)
    _draw_tracks(ax, tracks)
    _axes_3d(ctx, ax, ch)
    ax.set_title(_title(r, name), fontsize=6.5, pad=0)
    return [(r.label, name, float(tt), robot, float(xx), float(yy), float(zz), int(lead), int(cr))
            for robot, lead, t, x, y, z, crashed in tracks for tt, xx, yy, zz, cr in zip(t, x, y, z, crashed)]


def fig_champions(ctx):
    runs = champion_runs(ctx)
    rows = []
    with ctx.style():
        fig = ctx.figure(DOUBLE_COLUMN_IN, 0.6 + 2.3 * len(runs))
        gs = fig.add_gridspec(len(runs) + 1, 2, height_ratios=[1.0] * len(runs) + [0.08])
        for i, r in enumerate(runs):
            for j, name in enumerate(CHAMPIONS):
                rows += _champion_axis(ctx, fig.add_subplot(gs[i, j], projection="3d"), r, name)
        legend_row(fig, gs[len(runs), :],
                   [ctx.line(color=RED, lw=1.3, marker="o", ms=2.5, label="leader (dot: start)"),
                    ctx.line(color=BLUE, lw=0.6, label="followers"),
                    ctx.line(color="black", marker="x", ls="none", ms=3, label="crashed robot (after the crash)")], 3)
        fig.suptitle("Champion trajectories (re-simulated; drawn at %g Hz)" % DRAW_HZ)
        paths = ctx.save(fig, "champions")
    return paths + [ctx.csv("champions", TRAJECTORY_HEADER, rows)]


# --- velocity (SM4)

VELOCITY_HEADER = ("run", "champion", "quantity", "role", "bin_lo", "bin_hi", "count", "density", "n", "mean", "std")
QUANTITIES = (("speed", "speed |v| (m/s)"), ("along", "along the flock's heading (m/s)"),
              ("across", "across it, left + (m/s)"))
MIN_HEADING_SPEED_MPS = 0.05


def velocity_samples(run, champion):
    """Per role ('leader', 'followers'): speed, along and across (m/s) of the
    robots still flying, after the metrics start; along/across are relative
    to the flock's mean horizontal velocity at that sample (samples where the
    flock's mean speed is below 0.05 m/s have no direction and are left out
    of along/across)."""
    c = columns(champion)
    out = {role: {"speed": [], "along": [], "across": []} for role in ("leader", "followers")}
    sel = (c["t"] >= run.metric_start_s - 1e-9) & (c["crashed"] == 0)
    order = np.argsort(c["t"][sel], kind="stable")
    t, vx, vy, vz = (c[k][sel][order] for k in ("t", "vx", "vy", "vz"))
    lead = c["is_leader"][sel][order] > 0
    for idx in np.split(np.arange(t.size), np.flatnonzero(np.diff(t)) + 1):
        if idx.size == 0:
            continue
        mx, my = float(np.mean(vx[idx])), float(np.mean(vy[idx]))
        norm = math.hypot(mx, my)
        for k in idx:
            role = out["leader" if lead[k] else "followers"]
            role["speed"].append(math.sqrt(vx[k] ** 2 + vy[k] ** 2 + vz[k] ** 2))
            if norm >= MIN_HEADING_SPEED_MPS:
                role["along"].append((vx[k] * mx + vy[k] * my) / norm)
                role["across"].append((-vx[k] * my + vy[k] * mx) / norm)
    return out


def velocity_edges(values):
    lo, hi = min(values), max(values)
    if hi - lo < 1e-6:
        lo, hi = lo - 0.05, hi + 0.05
    return np.linspace(lo, hi, HIST_BINS + 1)


def _velocity_axis(ax, samples, q, head):
    """Histograms of one quantity, leader against followers; the CSV rows."""
    both = samples["leader"][q] + samples["followers"][q]
    if not both:
        ax.text(0.5, 0.5, "no samples", ha="center", va="center", transform=ax.transAxes)
        return []
    edges, rows = velocity_edges(both), []
    for role, colour in (("followers", BLUE), ("leader", RED)):
        vals = samples[role][q]
        counts, dens = histogram(vals, edges)
        mean, std = (float(np.mean(vals)), float(np.std(vals))) if vals else (math.nan, math.nan)
        rows += [head + (q, role, float(edges[k]), float(edges[k + 1]), counts[k], dens[k], len(vals), mean, std)
                 for k in range(HIST_BINS)]
        if vals:
            label = "%s (mean %s)" % (role, ("%.2f" % mean).replace("-0.00", "0.00"))
            ax.stairs(dens, edges, fill=role == "followers", color=colour, alpha=0.45 if role == "followers" else 1,
                      lw=1.0, label=label)
    ax.legend(loc="upper right", fontsize=5.5, handlelength=1.2)
    return rows


def fig_velocity(ctx):
    runs = champion_runs(ctx)
    items = [(r, name) for r in runs for name in CHAMPIONS
             if name in r.champions and not (name == "min_Y" and same_flight(r))]
    rows = []
    with ctx.style():
        fig = ctx.figure(DOUBLE_COLUMN_IN, 0.5 + 1.35 * len(items))
        axes = fig.subplots(len(items), 3, squeeze=False)
        for i, (r, name) in enumerate(items):
            samples = velocity_samples(r, r.champions[name])
            for j, (q, qlabel) in enumerate(QUANTITIES):
                rows += _velocity_axis(axes[i, j], samples, q, (r.label, name))
                axes[i, j].set_title("%s: %s" % (r.trajectory, q), fontsize=6.5)
                axes[-1, j].set_xlabel(qlabel)
            axes[i, 0].set_ylabel("%s %s\ndensity (per m/s)" % (r.label, "min F" if name == "min_F" else "min Υ"))
        fig.suptitle("Champions' velocities, leader against followers (flying robots, after settling)")
        paths = ctx.save(fig, "velocity")
    return paths + [ctx.csv("velocity", VELOCITY_HEADER, rows)]
