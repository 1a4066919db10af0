"""Flocking statistics per generation and their distributions (paper Fig. 8)."""

import numpy as np

from ..output import BLUE, DOUBLE_COLUMN_IN, RUN_COLOURS, SINGLE_COLUMN_IN
from ..stats import histogram, quartiles, share
from .base import HIST_BINS, Skip, flights_in_order, integer_ticks, need_generations

METRICS = (
    ("alignment", "alignment\nφa (–)", lambda f: f.alignment),
    ("speed_mps", "flock speed\n(m/s)", lambda f: f.speed),
    ("spacing_m", "spacing\n(m, log)", lambda f: f.spacing),
    ("tracking_error_m", "tracking error\n(m, symlog)", lambda f: f.tracking_error),
)
CRASHES = (("crash_rate", lambda f: f.crashed_robots > 0, "-", "a robot crashed"),
           ("leader_crash_rate", lambda f: f.leader_crashed, "--", "the leader crashed"))
LOG_QUANTITIES = ("spacing_m", "tracking_error_m")
HEADER = ("panel", "run", "generation", "quantity", "n", "q1", "median", "q3")
DIST_HEADER = ("panel", "quantity", "bin_lo", "bin_hi", "count", "share", "n", "below", "above")


def ok_flights_per_generation(run):
    return [[f for f in run.flights_of(g.generation) if f.ok] for g in run.generations]


def _run_lines(axes, panel, r, colour):
    """One run's median/IQR per statistic and crash shares; the CSV rows."""
    rows, per_gen = [], ok_flights_per_generation(r)
    gens = list(range(len(per_gen)))
    for ax, (q, _, get) in zip(axes, METRICS):
        qs = [quartiles([get(f) for f in fl]) for fl in per_gen]
        rows += [(panel.title, r.label, g, q, cnt, q1, med, q3) for g, (cnt, q1, med, q3) in zip(gens, qs)]
        ax.fill_between(gens, [x[1] for x in qs], [x[3] for x in qs], color=colour, alpha=0.25, lw=0)
        ax.plot(gens, [x[2] for x in qs], color=colour, lw=1.0, label=r.label)
    for q, flag, ls, label in CRASHES:
        sh = [share([flag(f) for f in fl]) for fl in per_gen]
        rows += [(panel.title, r.label, g, q, cnt, None, s, None) for g, (cnt, s) in zip(gens, sh)]
        axes[-1].plot(gens, [100 * s for _, s in sh], color=colour, ls=ls, lw=1.0,
                      label=label + ((", " + r.label) if len(panel.runs) > 1 else ""))
    return rows


def _objective_lines(axes, panel):
    obj = panel.runs[0].experiment.get("objective", {})
    for i, keys in ((1, ("speed_floor_mps", "speed_target_mps")), (2, ("spacing_min_m", "spacing_max_m"))):
        for key in keys:
            if isinstance(obj.get(key), (int, float)):
                axes[i].axhline(obj[key], color="black", ls=":", lw=0.7)


def _metric_scales(ctx, axes):
    axes[2, 0].set_yscale("log")
    axes[2, 0].yaxis.set_major_locator(ctx.mpl.ticker.LogLocator(subs=(1.0, 2.0, 5.0)))
    axes[2, 0].yaxis.set_major_formatter(ctx.plain_numbers())
    axes[2, 0].yaxis.set_minor_formatter(ctx.mpl.ticker.NullFormatter())
    axes[3, 0].set_yscale("symlog", linthresh=0.1, linscale=0.6)
    axes[3, 0].yaxis.set_major_formatter(ctx.plain_numbers())
    axes[3, 0].set_ylim(bottom=0)
    axes[0, 0].set_ylim(min(-0.05, axes[0, 0].get_ylim()[0]), 1.05)
    axes[-1, 0].set_ylim(-3, 103)


def fig_metrics(ctx):
    need_generations(ctx)
    rows = []
    with ctx.style():
        n = len(ctx.panels)
        fig = ctx.figure(DOUBLE_COLUMN_IN if n > 1 else SINGLE_COLUMN_IN + 0.5, 6.4)
        axes = fig.subplots(len(METRICS) + 1, n, squeeze=False, sharex="col", sharey="row")
        for j, panel in enumerate(ctx.panels):
            for r in panel.runs:
                rows += _run_lines(axes[:, j], panel, r, ctx.colour[r.label] if len(panel.runs) > 1 else BLUE)
            _objective_lines(axes[:, j], panel)
            axes[0, j].set_title(panel.title)
            axes[-1, j].set_xlabel("generation")
            integer_ticks(ctx, axes[-1, j])
            for ax in axes[:, j]:
                ax.grid(True)
        for i, (_, label, _) in enumerate(METRICS):
            axes[i, 0].set_ylabel(label)
        axes[-1, 0].set_ylabel("flights with\na crash (%)")
        _metric_scales(ctx, axes)
        axes[-1, 0].legend(loc="upper right", fontsize=5.5)
        if any(len(p.runs) > 1 for p in ctx.panels):
            axes[0, 0].legend(loc="lower right", fontsize=5.5)
        fig.suptitle("Flocking statistics per generation: median and IQR of the generation's flights\n"
                     "(dotted: the objective's speed floor and target, spacing bounds)")
        paths = ctx.save(fig, "metrics")
    return paths + [ctx.csv("metrics", HEADER, rows)]


# --- metrics-distributions

def evolved_flights(panel):
    """The ok flights of generations 1.. that generations.jsonl records (a
    generation still being flown is left out, as in every figure)."""
    return [f for r in panel.runs for f in flights_in_order(r)
            if f.phase == "evolve" and f.ok and f.generation < len(r.generations)]


def distribution_edges(q, values):
    """Alignment and speed: linear bins over their range; spacing and tracking
    error: log bins from the smallest value of at least 1 mm to the 99th
    percentile (at least a decade)."""
    if q in LOG_QUANTITIES:
        pos = values[values >= 1e-3]
        lo = float(pos.min()) if pos.size else 1e-3
        return np.geomspace(lo, max(float(np.percentile(values, 99)), lo * 10), HIST_BINS + 1)
    lo, hi = float(values.min()), float(values.max())
    if hi - lo < 1e-9:
        lo, hi = lo - 0.5, hi + 0.5
    return np.linspace(lo, hi, HIST_BINS + 1)


def _finite(values):
    a = np.asarray(values, dtype=float)
    return a[np.isfinite(a)]


def _distribution_axis(ctx, ax, data, q, label, get):
    """Values beyond the end bins are counted in them ('below', 'above' in the CSV)."""
    allv = _finite([get(f) for fl in data.values() for f in fl])
    if allv.size == 0:
        return []
    edges, rows = distribution_edges(q, allv), []
    for k, (title, flights) in enumerate(data.items()):
        v = _finite([get(f) for f in flights])
        if v.size == 0:
            continue
        below, above = int((v < edges[0]).sum()), int((v > edges[-1]).sum())
        counts, _ = histogram(np.clip(v, edges[0], edges[-1]), edges)
        shares = [c / v.size for c in counts]
        rows += [(title, q, float(edges[b]), float(edges[b + 1]), counts[b], shares[b], int(v.size), below, above)
                 for b in range(HIST_BINS)]
        extra = "" if not (below or above) else ", %d in the end bins" % (below + above)
        ax.stairs([100 * x for x in shares], edges, color=RUN_COLOURS[k % len(RUN_COLOURS)], lw=1.0,
                  label="%s: %d flights%s" % (title, v.size, extra))
    if q in LOG_QUANTITIES:
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(ctx.plain_numbers())
    ax.set_xlabel(label.replace("\n", " ").replace(", log", "").replace(", symlog", "")
                  + (" (log bins)" if q in LOG_QUANTITIES else ""))
    ax.set_ylabel("flights per bin (%)")
    ax.set_ylim(bottom=0)
    ax.grid(True)
    ax.legend(loc="best", fontsize=5.5)
    return rows


def fig_metrics_distributions(ctx):
    """Histograms of the statistics over every evolved flight, one line per
    panel, as the share of the panel's flights per bin."""
    data = {p.title: evolved_flights(p) for p in ctx.panels}
    if not any(data.values()):
        raise Skip("no evolved flight recorded yet (generation 1 onwards)")
    rows = []
    with ctx.style():
        fig = ctx.figure(DOUBLE_COLUMN_IN, 3.9)
        for ax, (q, label, get) in zip(fig.subplots(2, 2).ravel(), METRICS):
            rows += _distribution_axis(ctx, ax, data, q, label, get)
        fig.suptitle("Flocking statistics over every evolved flight")
        paths = ctx.save(fig, "metrics-distributions")
    return paths + [ctx.csv("metrics-distributions", DIST_HEADER, rows)]
