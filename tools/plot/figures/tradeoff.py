"""F against P at generations 5, 10, 20, 50 (paper Fig. 6), with P from the
online discriminator and, where flights.jsonl records it, the pretrained one."""

import math

import numpy as np

from ..output import DOUBLE_COLUMN_IN, SINGLE_COLUMN_IN
from .base import CLIP, Skip, clip, flights_in_order, legend_row, symlog

TRADEOFF_GENERATIONS = (5, 10, 20, 50)
HEADER = ("panel", "run", "up_to_generation", "task_id", "generation", "F", "P", "P_pretrained")


def snapshots(runs):
    reached = max(len(r.generations) for r in runs) - 1
    snaps = [g for g in TRADEOFF_GENERATIONS if g <= reached]
    if not snaps:
        raise Skip("needs generation %d (the runs reached %d)" % (TRADEOFF_GENERATIONS[0], max(reached, 0)))
    return snaps


def tradeoff_flights(panel, snap):
    """Every ok flight with finite F and P flown up to generation `snap`, with
    its run, for runs that reached it."""
    return [(r, f) for r in panel.runs if snap < len(r.generations) for f in flights_in_order(r)
            if f.generation <= snap and f.ok and math.isfinite(f.F) and math.isfinite(f.P)]


def _scatter(ax, pts, colour_of):
    """Draws the points; returns whether any has a pretrained P."""
    x = [clip(f.F) for _, f in pts]
    col = [colour_of(f.generation) for _, f in pts]
    ax.scatter(x, [f.P for _, f in pts], s=5, c=col, marker="o", linewidths=0, zorder=3)
    pre = [(xx, f.P_pretrained, c) for xx, (_, f), c in zip(x, pts, col) if math.isfinite(f.P_pretrained)]
    if pre:
        ax.scatter([p[0] for p in pre], [p[1] for p in pre], s=9, marker="^", facecolors="none",
                   edgecolors=[p[2] for p in pre], linewidths=0.5, zorder=2)
    return bool(pre)


def _axis(ctx, ax, panel, snap, pts, first_column):
    if not pts:
        ax.text(0.5, 0.5, "generation %d\nnot reached" % snap, ha="center", va="center", transform=ax.transAxes)
    ax.axvline(panel.kappa, color="black", ls="--", lw=0.7)
    xs = [clip(f.F) for _, f in pts] + [panel.kappa]
    symlog(ctx, ax, "x", min(xs), max(xs))
    ax.set_ylim(-0.02, 1.05)
    ax.tick_params(labelleft=first_column)
    ax.grid(True)
    ax.set_title("%s: generations 0–%d" % (panel.trajectory, snap), fontsize=6.5)
    if first_column:
        ax.set_ylabel("P (%s)" % panel.experiment)


def _legend(ctx, fig, row, any_pretrained):
    handles = [ctx.line(marker="o", ls="none", color="grey", ms=3, label="P, online discriminator")]
    if any_pretrained:
        handles.append(ctx.line(marker="^", ls="none", mfc="none", color="grey", ms=3.5,
                                label="P, pretrained discriminator"))
    handles.append(ctx.line(color="black", ls="--", lw=0.7, label="κ"))
    legend_row(fig, row, handles, len(handles))


def fig_tradeoff(ctx):
    snaps = snapshots(ctx.runs)
    rows, any_pretrained, clipped = [], False, False
    n, m = len(ctx.panels), len(snaps)
    with ctx.style():
        fig = ctx.figure(DOUBLE_COLUMN_IN if m > 1 else SINGLE_COLUMN_IN + 0.6, 0.7 + 1.6 * n)
        gs = fig.add_gridspec(n + 1, m, height_ratios=[1.0] * n + [0.12])
        cmap, norm = ctx.mpl.colormaps["viridis"], ctx.mpl.colors.Normalize(vmin=0, vmax=snaps[-1])
        axes = np.array([[fig.add_subplot(gs[i, j]) for j in range(m)] for i in range(n)])
        for i, panel in enumerate(ctx.panels):
            for j, snap in enumerate(snaps):
                pts = tradeoff_flights(panel, snap)
                rows += [(panel.title, r.label, snap, f.task_id, f.generation, f.F, f.P, f.P_pretrained)
                         for r, f in pts]
                clipped |= any(abs(f.F) > CLIP for _, f in pts)
                if pts:
                    any_pretrained |= _scatter(axes[i, j], pts, lambda g: cmap(norm(g)))
                _axis(ctx, axes[i, j], panel, snap, pts, j == 0)
        for ax in axes[-1]:
            ax.set_xlabel("F (symlog%s)" % ("; > 10⁴ at 10⁴" if clipped else ""))
        _legend(ctx, fig, gs[n, :], any_pretrained)
        fig.colorbar(ctx.mpl.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, label="generation", shrink=0.8,
                     aspect=30)
        fig.suptitle("Flocking against privacy: every ok flight up to the generation")
        paths = ctx.save(fig, "tradeoff")
    return paths + [ctx.csv("tradeoff", HEADER, rows)]
