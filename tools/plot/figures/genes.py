"""The population's genes over the run (supplementary SM1): one strip per
gene (its axis spans the gene's bounds), generations along x, the share of
the population in each of GENE_BINS bins as colour, the median as a dashed
line; one column per panel."""

import math

import numpy as np

from ..output import DOUBLE_COLUMN_IN, SINGLE_COLUMN_IN
from ..schema import GENES
from .base import integer_ticks, need_generations

GENE_BINS = 20
GAP = 0.25  # between strips, in strip heights
MEDIAN_COLOUR = "#d9822b"
HEADER = ("panel", "gene", "lower", "upper", "generation", "bin", "u_lo", "u_hi", "count", "share")
MEDIAN_HEADER = ("panel", "gene", "generation", "n", "median", "median_normalised")
EDGES = np.linspace(0.0, 1.0, GENE_BINS + 1)


def population_genes(panel, g, i):
    """Gene i of every individual of generation g's population, pooled over the panel's runs."""
    return [r.flights[p[0]].genes[i] for r in panel.runs if g < len(r.generations) for p in r.generations[g].population]


def gene_density(panel, i):
    """(grid [bin, generation] of shares, normalised medians, CSV rows, median rows) of gene i."""
    gene, lower, upper = GENES[i]
    grid, meds, rows, med_rows = np.zeros((GENE_BINS, panel.generations)), [], [], []
    for g in range(panel.generations):
        vals = population_genes(panel, g, i)
        counts, _ = np.histogram(np.clip((np.asarray(vals, dtype=float) - lower) / (upper - lower), 0.0, 1.0),
                                 bins=EDGES)
        total = max(len(vals), 1)
        grid[:, g] = counts / total
        rows += [(panel.title, gene, lower, upper, g, b, float(EDGES[b]), float(EDGES[b + 1]), int(counts[b]),
                  float(counts[b]) / total) for b in range(GENE_BINS)]
        med = float(np.median(vals)) if vals else math.nan
        meds.append((med - lower) / (upper - lower))
        med_rows.append((panel.title, gene, g, len(vals), med, meds[-1]))
    return grid, meds, rows, med_rows


def _gene_column(ctx, ax, panel):
    rows, med_rows, image, G = [], [], None, panel.generations
    for i in range(len(GENES)):
        grid, meds, r, m = gene_density(panel, i)
        rows += r
        med_rows += m
        base = -(i + 1) * (1 + GAP)  # strips top-down in schema order
        image = ax.pcolormesh(np.arange(G + 1) - 0.5, base + EDGES, grid, cmap="Blues", vmin=0.0, vmax=1.0,
                              shading="flat", rasterized=True)
        ax.plot(range(G), [base + v for v in meds], color=MEDIAN_COLOUR, lw=0.6, ls=(0, (2, 1.5)))
        ax.axhspan(base, base + 1, fill=False, lw=0.4, edgecolor="0.4")
    ax.set_yticks([-(i + 1) * (1 + GAP) + 0.5 for i in range(len(GENES))])
    ax.set_yticklabels(["%s [%g, %g]" % g for g in GENES], fontsize=5.8)
    ax.tick_params(axis="y", length=0)
    ax.set_ylim(-len(GENES) * (1 + GAP) - 0.1, -GAP + 0.1)
    ax.set_xlim(-0.5, G - 0.5)
    for side in ("left", "right", "top"):
        ax.spines[side].set_visible(False)
    ax.set_title(panel.title)
    ax.set_xlabel("generation")
    integer_ticks(ctx, ax)
    return rows, med_rows, image


def fig_genes(ctx):
    need_generations(ctx)
    rows, med_rows = [], []
    with ctx.style():
        n = len(ctx.panels)
        fig = ctx.figure(DOUBLE_COLUMN_IN if n > 1 else SINGLE_COLUMN_IN + 0.6, 7.2)
        axes = fig.subplots(1, n, squeeze=False, sharey=True)[0]
        for ax, panel in zip(axes, ctx.panels):
            r, m, image = _gene_column(ctx, ax, panel)
            rows += r
            med_rows += m
        fig.colorbar(image, ax=axes, location="bottom", shrink=0.6, aspect=40, pad=0.01,
                     label="share of the population in the bin (each strip spans the gene's bounds, lower at "
                           "the bottom; dashed orange: median)")
        fig.suptitle("Genes of the population per generation")
        paths = ctx.save(fig, "genes")
    return paths + [ctx.csv("genes", HEADER, rows), ctx.csv("genes-median", MEDIAN_HEADER, med_rows)]
