"""Figures of flock-eval's reports (flock-plot --eval FILE.json): the
supplementary material's generalisation matrix (SM2, from `flock-eval
matrix`) and noise robustness (SM3, from `flock-eval champions`). Their CSVs
hold the reports' numbers unchanged, one row per verdict."""

import numpy as np

from ..evalfile import ADVERSARIES, VERDICT_FIELDS, ChampionsReport, MatrixReport
from ..output import DOUBLE_COLUMN_IN
from ..schema import TRAJECTORY_ORDER
from .base import Skip

MATRIX_HEADER = ("order", "noise_variance", "discriminator", "flight_set") + VERDICT_FIELDS
NOISE_HEADER = ("run", "trajectory", "order", "leader", "controller", "noise_variance", "adversary") + \
    VERDICT_FIELDS + ("majority_baseline",)
# SM3 draws the min-Υ champion (the private controller); its CSV has every controller.
NOISE_CONTROLLER = "min_Y"
ADVERSARY_STYLE = {"final": ("#1f5fa8", "o", "final D"), "pretrained": ("#7b3fa0", "s", "pretrained D"),
                   "retrained": ("#c8312b", "^", "retrained adversary")}
ORDERS = ("index", "shuffled")


def _reports(ctx, kind, what):
    reps = [e for e in ctx.evals if isinstance(e, kind)]
    if not reps:
        raise Skip("needs a flock-eval %s report (--eval FILE.json)" % what)
    return reps


def _order_key(order):
    return (ORDERS.index(order) if order in ORDERS else len(ORDERS), order)


def _trajectory_key(t):
    return (TRAJECTORY_ORDER.index(t) if t in TRAJECTORY_ORDER else len(TRAJECTORY_ORDER), t)


def matrix_rows(reports):
    return [(m.order, s2, d, f) + (m.cell(s2, d, f).row() if m.cell(s2, d, f) else (None,) * len(VERDICT_FIELDS))
            for m in reports for s2, _ in m.tables for d in m.discriminators for f in m.flight_sets]


def _heatmap(ax, m, s2, cells, norm, cmap):
    acc = np.array([[np.nan if c is None else c.accuracy for c in row] for row in cells], dtype=float)
    image = ax.imshow(acc, cmap=cmap, norm=norm, aspect="auto")
    for i, row in enumerate(cells):
        for j, c in enumerate(row):
            text = "–" if c is None else "%.0f" % (100 * c.accuracy)
            ax.text(j, i, text, ha="center", va="center", fontsize=6,
                    color="white" if c is not None and c.accuracy < 0.6 else "black")
    ax.set_xticks(range(len(m.flight_sets)), [f + "\nmin-Υ" for f in m.flight_sets])
    ax.set_yticks(range(len(m.discriminators)), m.discriminators)
    ax.set_title("%s order, σ² = %g m²" % (m.order, s2), fontsize=6.5)
    return image


def fig_generalisation(ctx):
    reports = sorted(_reports(ctx, MatrixReport, "matrix"), key=lambda m: _order_key(m.order))
    cols = max(len(m.tables) for m in reports)
    with ctx.style():
        fig = ctx.figure(DOUBLE_COLUMN_IN, 0.6 + 1.7 * len(reports))
        axes = fig.subplots(len(reports), cols, squeeze=False)
        norm, cmap = ctx.mpl.colors.Normalize(vmin=0, vmax=1), ctx.mpl.colormaps["viridis"]
        for i, m in enumerate(reports):
            for j in range(cols):
                if j >= len(m.tables):
                    axes[i, j].set_axis_off()
                    continue
                s2, cells = m.tables[j]
                image = _heatmap(axes[i, j], m, s2, cells, norm, cmap)
                axes[i, j].tick_params(labelleft=j == 0)
        fig.colorbar(image, ax=axes, label="accuracy (chance %.0f %%)" % (100 * reports[0].chance), shrink=0.8)
        fig.suptitle("Generalisation: discriminators (rows) on fresh flights of each run's min-Υ champion, "
                     "accuracy %%, %d flights each" % reports[0].flights)
        paths = ctx.save(fig, "generalisation")
    return paths + [ctx.csv("generalisation", MATRIX_HEADER, matrix_rows(reports))]


def noise_rows(reports):
    rows = []
    for r in reports:
        for role, ctl in r.controllers.items():
            for s2, verdicts in ctl.observations:
                for a in ADVERSARIES:
                    v = verdicts.get(a)
                    rows.append((r.run, r.trajectory, r.order, r.leader, role, s2, a)
                                + (v.row() + (v.majority,) if v else (None,) * (len(VERDICT_FIELDS) + 1)))
    return rows


def _noise_panel(ax, r):
    ctl = r.controllers.get(NOISE_CONTROLLER)
    if ctl is None:
        ax.text(0.5, 0.5, "no %s controller" % NOISE_CONTROLLER, ha="center", va="center", transform=ax.transAxes)
        return
    x = np.arange(len(ctl.observations))
    for k, a in enumerate(ADVERSARIES):
        colour, marker, label = ADVERSARY_STYLE[a]
        pts = [(i, v[a]) for i, (_, v) in enumerate(ctl.observations) if v.get(a) is not None]
        if not pts:
            continue
        xs = np.array([p[0] for p in pts]) + (k - 1) * 0.08
        acc = np.array([p[1].accuracy for p in pts])
        # Clamped: an interval's rounded end can lie a hair inside 0 or 100 %.
        err = np.maximum(0.0, [[p[1].accuracy - p[1].lo for p in pts], [p[1].hi - p[1].accuracy for p in pts]])
        ax.errorbar(xs, acc, yerr=err, color=colour, marker=marker, ms=3, lw=0.9, capsize=1.5, label=label)
    ax.axhline(r.chance, color="black", ls=":", lw=0.8, label="chance")
    ax.set_xticks(x, ["%g" % s2 for s2, _ in ctl.observations])
    ax.set_ylim(-0.02, 1.04)
    ax.grid(True)
    ax.set_title("%s, %s order, leader %s" % (r.trajectory, r.order, r.leader), fontsize=6.5)


def fig_noise(ctx):
    reports = _reports(ctx, ChampionsReport, "champions")
    trajectories = sorted({r.trajectory for r in reports}, key=_trajectory_key)
    columns = sorted({(r.order, r.leader) for r in reports}, key=lambda k: (_order_key(k[0]), k[1]))
    with ctx.style():
        fig = ctx.figure(DOUBLE_COLUMN_IN, 0.8 + 1.5 * len(trajectories))
        axes = fig.subplots(len(trajectories), len(columns), squeeze=False, sharey=True)
        for r in reports:
            ax = axes[trajectories.index(r.trajectory), columns.index((r.order, r.leader))]
            _noise_panel(ax, r)
        for ax in axes.flat:
            if not ax.has_data():
                ax.set_axis_off()
        for ax in axes[-1]:
            ax.set_xlabel("observation noise σ² (m²)")
        for ax in axes[:, 0]:
            ax.set_ylabel("accuracy")
        first = next((a for a in axes.flat if a.has_data()), None)
        if first is not None:
            first.legend(fontsize=5, loc="center right")
        fig.suptitle("Noise robustness: accuracy naming the leader of the min-Υ champion's fresh flights "
                     "(95 % Wilson intervals)")
        paths = ctx.save(fig, "noise")
    return paths + [ctx.csv("noise", NOISE_HEADER, noise_rows(reports))]
