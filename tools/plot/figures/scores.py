"""F and Υ per generation (paper Figs. 3 and 4) and P of the population with
the discriminator's accuracy (Fig. 5)."""

import numpy as np

from ..output import BLUE, DOUBLE_COLUMN_IN, RED
from ..stats import BOX_FIELDS, box_stats, worst_for_nonfinite
from .base import (CLIP, RUN_MARKERS, clip, draw_boxes, generation_axis, need_generations, panel_rows,
                   symlog)

SCORE_HEADER = ("panel", "trajectory", "experiment", "run", "generation", "group") + BOX_FIELDS + ("kappa",)
# Index of a score in generations.jsonl's population and offspring tuples.
POPULATION_INDEX = {"F": 1, "P": 2, "Y": 3}
OFFSPRING_INDEX = {"F": 2, "P": 3, "Y": 4}
SYMBOL = {"F": "F", "Y": "Υ"}


def _values(gen, score, group):
    if group == "population":
        return [p[POPULATION_INDEX[score]] for p in gen.population]
    return [o[OFFSPRING_INDEX[score]] for o in gen.offspring]


def _box(values):
    a, bad = worst_for_nonfinite(values)
    return box_stats(a, bad)


def score_boxes(panel, score):
    """{group: [(generation, box)]} pooled over the panel's runs, and the CSV
    rows (pooled, then per run when the panel has several)."""
    pooled = {"population": [], "new": []}
    rows = []
    head = (panel.title, panel.trajectory, panel.experiment)
    for g in range(panel.generations):
        gens = [(r, r.generations[g]) for r in panel.runs if g < len(r.generations)]
        for group in pooled:
            b = _box([v for _, gen in gens for v in _values(gen, score, group)])
            if b is None:
                continue
            pooled[group].append((g, b))
            rows.append(head + (panel.label(), g, group) + tuple(b[f] for f in BOX_FIELDS) + (panel.kappa,))
            for r, gen in gens if len(panel.runs) > 1 else ():
                b1 = _box(_values(gen, score, group))
                if b1 is not None:
                    rows.append(head + (r.label, g, group) + tuple(b1[f] for f in BOX_FIELDS) + (panel.kappa,))
    return pooled, rows


def _run_medians(ctx, ax, panel, score):
    for r in panel.runs:
        meds = [(g, float(np.median(worst_for_nonfinite(_values(gen, score, "population"))[0])))
                for g, gen in enumerate(r.generations) if gen.population]
        ax.plot([m[0] for m in meds], [clip(m[1]) for m in meds], color=ctx.colour[r.label],
                lw=0.7, marker=".", ms=2, label="population median, " + r.label)


def _score_panel(ctx, ax, panel, pooled, score):
    for group, colour, dx in (("population", BLUE, -0.2), ("new", RED, 0.2)):
        draw_boxes(ax, [b for _, b in pooled[group]], [g + dx for g, _ in pooled[group]], colour, True)
    if len(panel.runs) > 1:
        _run_medians(ctx, ax, panel, score)
    ax.axhline(panel.kappa, color="black", ls="--", lw=0.8, label="κ = %g" % panel.kappa)
    drawn = [clip(v) for grp in pooled.values() for _, b in grp for v in (b["min"], b["max"])] + [panel.kappa]
    symlog(ctx, ax, "y", min(drawn), max(drawn))
    generation_axis(ctx, ax, panel)
    ax.set_title(panel.title)
    ax.grid(axis="y")


def _score_figure(ctx, score, name, title):
    need_generations(ctx)
    rows, clipped = [], False
    with ctx.style():
        fig, axes = panel_rows(ctx, len(ctx.panels), DOUBLE_COLUMN_IN, 1.75)
        for ax, panel in zip(axes, ctx.panels):
            pooled, panel_rows_ = score_boxes(panel, score)
            rows += panel_rows_
            clipped |= any(b["max"] > CLIP or b["min"] < -CLIP for grp in pooled.values() for _, b in grp)
            _score_panel(ctx, ax, panel, pooled, score)
        for ax in axes:
            ax.set_ylabel(SYMBOL[score] + " (symlog: linear in [−1, 1])" + ("\n> 10⁴ drawn at 10⁴" if clipped else ""))
        axes[-1].set_xlabel("generation")
        handles = [ctx.patch(facecolor=BLUE, alpha=0.55, label="population"),
                   ctx.patch(facecolor=RED, alpha=0.55, label="new chromosomes")]
        h, _ = axes[0].get_legend_handles_labels()
        axes[-1].legend(handles=handles + h, loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=min(5, 2 + len(h)))
        fig.suptitle(title)
        paths = ctx.save(fig, name)
    return paths + [ctx.csv(name, SCORE_HEADER, rows)]


def fig_fitness(ctx):
    return _score_figure(ctx, "F", "fitness", "Flocking loss F per generation")


def fig_genetic(ctx):
    return _score_figure(ctx, "Y", "genetic", "Genetic loss Υ per generation")


# --- privacy (Fig. 5)

ACC_TRAIN, ACC_HELD_OUT, ACC_MAJORITY = "#d9822b", "#2b8a3e", "#7b3fa0"
PRIVACY_HEADER = ("panel", "trajectory", "experiment", "run", "generation") + BOX_FIELDS
ACCURACY_HEADER = ("panel", "run", "generation", "train_accuracy", "held_out_accuracy", "held_out_windows",
                   "majority_share", "chance")


def privacy_boxes(panel):
    """[(generation, box of the population's finite P)] and the CSV rows."""
    boxes, rows = [], []
    for g in range(panel.generations):
        a = np.asarray([v for r in panel.runs if g < len(r.generations)
                        for v in _values(r.generations[g], "P", "population")], dtype=float)
        b = box_stats(a[np.isfinite(a)], int((~np.isfinite(a)).sum()))
        if b is not None:
            boxes.append((g, b))
            rows.append((panel.title, panel.trajectory, panel.experiment, panel.label(), g)
                        + tuple(b[f] for f in BOX_FIELDS))
    return boxes, rows


def _accuracy_lines(ctx, acc, panel):
    rows = []
    multi = len(panel.runs) > 1
    for i, r in enumerate(panel.runs):
        gs = [g.generation for g in r.generations]
        rows += [(panel.title, r.label, g.generation, g.train_accuracy, g.held_out_accuracy, g.held_out_windows,
                  g.majority_share, g.chance) for g in r.generations]
        mk = RUN_MARKERS[i % len(RUN_MARKERS)] if multi else None
        acc.plot(gs, [g.train_accuracy for g in r.generations], color=ACC_TRAIN, lw=1.0, marker=mk, ms=2)
        acc.plot(gs, [g.held_out_accuracy for g in r.generations], color=ACC_HELD_OUT, lw=1.0, ls="--",
                 marker=mk or ".", ms=2.5)
        acc.plot(gs, [g.majority_share for g in r.generations], color=ACC_MAJORITY, lw=0.7, ls="-.", marker=mk, ms=2)
    acc.axhline(panel.runs[0].chance, color="black", ls=":", lw=0.9)
    acc.set_ylim(-0.02, 1.05)
    acc.set_ylabel("discriminator accuracy")
    if multi:
        acc.legend(handles=[ctx.line(color="grey", marker=RUN_MARKERS[i % len(RUN_MARKERS)], ms=3, lw=0.6,
                                     label=r.label) for i, r in enumerate(panel.runs)],
                   loc="lower right", title="runs", fontsize=5.5, title_fontsize=5.5)
    return rows


def _privacy_legend(ctx, ax):
    handles = [ctx.patch(facecolor=BLUE, alpha=0.55, label="P of the population (left axis)"),
               ctx.line(color=ACC_TRAIN, lw=1.0, label="training accuracy (archive)"),
               ctx.line(color=ACC_HELD_OUT, lw=1.0, ls="--", marker=".", ms=2.5,
                        label="held-out accuracy (the generation's new flights)"),
               ctx.line(color=ACC_MAJORITY, lw=0.7, ls="-.", label="share of the archive's most common leader"),
               ctx.line(color="black", ls=":", lw=0.9, label="chance (1/N)")]
    ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.28), ncol=3)


def fig_privacy(ctx):
    need_generations(ctx)
    rows, acc_rows = [], []
    with ctx.style():
        fig, axes = panel_rows(ctx, len(ctx.panels), DOUBLE_COLUMN_IN, 1.75)
        for ax, panel in zip(axes, ctx.panels):
            boxes, panel_rows_ = privacy_boxes(panel)
            rows += panel_rows_
            draw_boxes(ax, [b for _, b in boxes], [g for g, _ in boxes], BLUE, False)
            ax.set_ylim(-0.02, 1.05)
            ax.set_ylabel("P = 1/(cross-entropy + γ)")
            generation_axis(ctx, ax, panel)
            ax.set_title(panel.title)
            acc_rows += _accuracy_lines(ctx, ax.twinx(), panel)
        axes[-1].set_xlabel("generation")
        _privacy_legend(ctx, axes[-1])
        fig.suptitle("Privacy loss P and the discriminator's accuracy per generation")
        paths = ctx.save(fig, "privacy")
    return paths + [ctx.csv("privacy", PRIVACY_HEADER, rows), ctx.csv("privacy-accuracy", ACCURACY_HEADER, acc_rows)]
