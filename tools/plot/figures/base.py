"""What every figure shares: Skip, panels (runs grouped by trajectory class
and experiment), the drawing Context, and axis helpers.

Panels: runs are grouped by (trajectory class, experiment name); each group is
a panel (the paper's rows), ordered line, sine, chevron, then other classes.
Runs of one experiment share a panel: box plots pool their individuals (one
box per generation; with several runs each run's median is drawn on top as a
line), line plots draw one line per run.
"""

import math
import os
from collections import OrderedDict

from .. import output
from ..schema import TRAJECTORY_ORDER

# Scores above CLIP (failed flights score 1e9) are drawn at CLIP; the CSVs
# keep the true values.
CLIP = 1e4
RUN_MARKERS = ("o", "s", "^", "v", "D", "P")
HIST_BINS = 40


class Skip(Exception):
    """The runs cannot support a figure; the message says why (one line)."""


class Panel:
    def __init__(self, trajectory, experiment, runs):
        self.trajectory = trajectory
        self.experiment = experiment
        self.runs = runs
        n = len(runs)
        self.title = "%s (%s%s)" % (trajectory, experiment, ", %d runs" % n if n > 1 else "")

    @property
    def generations(self):
        return max(len(r.generations) for r in self.runs)

    @property
    def kappa(self):
        return self.runs[0].kappa

    def label(self):
        """The CSV's run column for numbers pooled over the panel's runs."""
        return self.runs[0].label if len(self.runs) == 1 else "pooled"


def make_panels(runs):
    groups = OrderedDict()
    for r in runs:
        groups.setdefault((r.trajectory, r.name), []).append(r)

    def order(key):
        t, name = key
        return (TRAJECTORY_ORDER.index(t) if t in TRAJECTORY_ORDER else len(TRAJECTORY_ORDER), t, name)

    return [Panel(t, name, groups[(t, name)]) for (t, name) in sorted(groups, key=order)]


class Context:
    """The runs, their panels, flock-eval's reports (evals), where figures go,
    and matplotlib (Agg)."""

    def __init__(self, runs, out_dir, dpi, evals=()):
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.figure
        import matplotlib.lines
        import matplotlib.patches
        import mpl_toolkits.mplot3d  # noqa: F401  (registers the 3-D projection)
        self.mpl = matplotlib
        self.runs = runs
        self.evals = list(evals)
        self.panels = make_panels(runs)
        self.out_dir = out_dir
        self.dpi = dpi
        self.colour = {r.label: output.RUN_COLOURS[i % len(output.RUN_COLOURS)] for i, r in enumerate(runs)}

    def style(self):
        return self.mpl.rc_context(output.STYLE)

    def figure(self, width, height):
        return self.mpl.figure.Figure(figsize=(width, height), layout="constrained")

    def save(self, fig, name):
        return output.save_figure(fig, self.out_dir, name, self.dpi)

    def csv(self, name, header, rows):
        return output.write_csv(os.path.join(self.out_dir, name + ".csv"), header, rows)

    def line(self, **kw):
        """A legend handle for a line or marker."""
        return self.mpl.lines.Line2D([], [], **kw)

    def patch(self, **kw):
        return self.mpl.patches.Patch(**kw)

    def plain_numbers(self):
        return self.mpl.ticker.FuncFormatter(lambda x, _p: "%g" % x)


def need_generations(ctx):
    if not any(r.generations for r in ctx.runs):
        raise Skip("no generation recorded yet")


def integer_ticks(ctx, ax):
    ax.xaxis.set_major_locator(ctx.mpl.ticker.MaxNLocator(integer=True, nbins=10, steps=[1, 2, 5, 10]))


def generation_axis(ctx, ax, panel):
    ax.set_xlim(-0.7, panel.generations - 0.3)
    integer_ticks(ctx, ax)


def clip(v):
    return max(-CLIP, min(CLIP, v))


def _symlog_label(v, _pos):
    if v == 0:
        return "0"
    if abs(v) < 1e4:
        return "%g" % v
    return "%s10$^{%d}$" % ("−" if v < 0 else "", round(math.log10(abs(v))))


def _pad(v, up):
    if abs(v) <= 1:
        return v + (0.25 if up else -0.25)
    return v * 2.0 if (v > 0) == up else v / 2.0


def _decade_ticks(lo, hi):
    """Decades in [lo, hi] (0 when the range crosses it); thinned to at most
    7, always keeping 0 and 1 (κ's neighbourhood)."""
    ticks = [t for t in [-(10.0 ** k) for k in range(6, -1, -1)] + [0.0] + [10.0 ** k for k in range(7)]
             if lo <= t <= hi and (t != 0.0 or lo < 0)]
    while len(ticks) > 7:
        ticks = [t for k, t in enumerate(ticks) if k % 2 == 0 or t in (0.0, 1.0)]
    return ticks


def symlog(ctx, ax, axis, lo, hi):
    """A symlog axis, linear in [−1, 1], ticks as plain numbers below 10⁴,
    limits from the drawn range [lo, hi]."""
    (ax.set_yscale if axis == "y" else ax.set_xscale)("symlog", linthresh=1.0, linscale=0.8)
    which = ax.yaxis if axis == "y" else ax.xaxis
    which.set_major_formatter(ctx.mpl.ticker.FuncFormatter(_symlog_label))
    lo, hi = _pad(lo, False), _pad(hi, True)
    (ax.set_ylim if axis == "y" else ax.set_xlim)(lo, hi)
    which.set_major_locator(ctx.mpl.ticker.FixedLocator(_decade_ticks(lo, hi)))
    which.set_minor_locator(ctx.mpl.ticker.NullLocator())


def legend_row(fig, gridspec_row, handles, ncol):
    """A legend in its own row of the figure's grid, under every column."""
    ax = fig.add_subplot(gridspec_row)
    ax.set_axis_off()
    ax.legend(handles=handles, loc="center", ncol=ncol, frameon=False)


def draw_boxes(ax, boxes, positions, colour, clipped):
    """Box plots from precomputed statistics (the CSV's), display-clipped."""
    c = clip if clipped else (lambda v: v)
    stats = [{"med": c(b["median"]), "q1": c(b["q1"]), "q3": c(b["q3"]), "whislo": c(b["whislo"]),
              "whishi": c(b["whishi"]), "fliers": [c(v) for v in b["_flier_values"]]} for b in boxes]
    if not stats:
        return
    ax.bxp(stats, positions=positions, widths=0.36, patch_artist=True, manage_ticks=False,
           boxprops={"facecolor": colour, "edgecolor": colour, "alpha": 0.55, "linewidth": 0.5},
           medianprops={"color": "black", "linewidth": 0.7},
           whiskerprops={"color": colour, "linewidth": 0.5}, capprops={"color": colour, "linewidth": 0.5},
           flierprops={"marker": ".", "markersize": 2.0, "markerfacecolor": colour,
                       "markeredgecolor": colour, "alpha": 0.7})


def panel_rows(ctx, n, width, row_height):
    """A figure with one axis per panel, stacked; returns (fig, axes)."""
    fig = ctx.figure(width, 0.4 + row_height * n)
    return fig, fig.subplots(n, 1, squeeze=False)[:, 0]


def flights_in_order(run):
    return sorted(run.flights.values(), key=lambda f: f.task_id)
