"""The figures. Each figure function takes a Context and returns the paths it
wrote (PNG, SVG and the CSV of what it drew), or raises Skip with a one-line
reason when the runs cannot support it. FIGURES is the registry, in the
order --list shows and the default run draws."""

from collections import OrderedDict

from .base import Context, Skip  # noqa: F401  (the cli's interface)
from .champions import fig_champions, fig_velocity
from .evaluation import fig_generalisation, fig_noise
from .genes import fig_genes
from .metrics import fig_metrics, fig_metrics_distributions
from .pretrain import fig_pretrain
from .scores import fig_fitness, fig_genetic, fig_privacy
from .tradeoff import fig_tradeoff

FIGURES = OrderedDict([
    ("fitness", (fig_fitness, "Fig. 3: F per generation, box plots of the population (blue) and of the "
                              "generation's new chromosomes (red), κ; one panel per trajectory class")),
    ("genetic", (fig_genetic, "Fig. 4: the genetic loss Υ, drawn as fitness")),
    ("privacy", (fig_privacy, "Fig. 5: P of the population per generation (box plots) and the "
                              "discriminator's training and held-out accuracy, chance")),
    ("tradeoff", (fig_tradeoff, "Fig. 6: F against P of every flight up to generations 5, 10, 20, 50, "
                                "online and (where recorded) pretrained discriminator")),
    ("champions", (fig_champions, "Fig. 7: the min-F and min-Υ champions' trajectories in 3-D, leader "
                                  "marked, crashed robots' samples marked")),
    ("metrics", (fig_metrics, "Fig. 8: alignment, speed, spacing, tracking error (median, IQR) and crash "
                              "rate per generation")),
    ("metrics-distributions", (fig_metrics_distributions, "Fig. 8: histograms of those statistics over "
                                                          "every evolved flight")),
    ("genes", (fig_genes, "SM1: the population's genes per generation, scaled to each gene's bounds")),
    ("velocity", (fig_velocity, "SM4: leader and follower velocities in the champions (speed, along and "
                                "across the flock's heading)")),
    ("pretrain", (fig_pretrain, "pretraining: loss, training and held-out accuracy per epoch, chance")),
    ("generalisation", (fig_generalisation, "SM2: the generalisation matrix, each discriminator on fresh flights of "
                                            "each run's min-Υ champion, per σ² (flock-eval matrix, --eval)")),
    ("noise", (fig_noise, "SM3: accuracy against observation noise σ² of the final, pretrained and retrained "
                          "adversaries on the min-Υ champion (flock-eval champions, --eval)")),
])

NEEDS_CHAMPIONS = ("champions", "velocity")
# Figures drawn from flock-eval reports (--eval) alone; the others need run directories.
EVAL_FIGURES = ("generalisation", "noise")
