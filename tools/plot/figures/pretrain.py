"""The discriminator's pretraining curves (pretrain.json): loss, training and
held-out accuracy per epoch, chance."""

from collections import OrderedDict

from ..output import SINGLE_COLUMN_IN
from .base import Skip

HEADER = ("run", "experiment", "epoch", "loss", "train_accuracy", "held_out_accuracy", "chance")


def pretrained_runs(ctx):
    runs = [r for p in ctx.panels for r in p.runs if r.pretrain and r.pretrain["history"]]
    if not runs:
        raise Skip("pretrain.json has no history (weights given, or no pretraining)"
                   if any(r.pretrain for r in ctx.runs) else "no pretrain.json yet")
    return runs


def _curves(ctx, ax_loss, ax_acc, runs):
    # Runs with identical curves (same seed and pretraining settings) are drawn once.
    groups = OrderedDict()
    for r in runs:
        groups.setdefault(tuple(r.pretrain["history"]), []).append(r)
    many = len(groups) > 1
    for h, members in groups.items():
        ep = [x[0] for x in h]
        colour = ctx.colour[members[0].label]
        who = ", ".join(m.label for m in members) + (" (identical)" if len(members) > 1 else "")
        ax_loss.plot(ep, [x[1] for x in h], color=colour, lw=1.0, marker=".", ms=2.5, label=who)
        ax_acc.plot(ep, [x[2] for x in h], color=colour, lw=1.0, label="training" + (", " + who if many else ""))
        ax_acc.plot(ep, [x[3] for x in h], color=colour, lw=1.0, ls="--", marker=".", ms=2.5,
                    label="held-out flights" + (", " + who if many else ""))
    return many


def _axes(ctx, ax_loss, ax_acc, chance, many):
    ax_acc.axhline(chance, color="black", ls=":", lw=0.9, label="chance (1/N)")
    ax_loss.set_yscale("log")
    ax_loss.yaxis.set_major_formatter(ctx.plain_numbers())
    ax_loss.yaxis.set_minor_formatter(ctx.mpl.ticker.FuncFormatter(
        lambda x, _p: "%g" % x if ("%.0e" % x)[0] in "25" else ""))
    ax_loss.set_ylabel("training loss\n(cross-entropy, log)")
    ax_acc.set_ylabel("accuracy")
    ax_acc.set_ylim(-0.02, 1.02)
    ax_acc.set_xlabel("epoch")
    for ax in (ax_loss, ax_acc):
        ax.grid(True)
    ax_loss.legend(fontsize=5.5)
    ax_acc.legend(fontsize=5.5, loc="lower right", ncol=2 if many else 1)


def fig_pretrain(ctx):
    runs = pretrained_runs(ctx)
    rows = [(r.label, r.name, e, loss, tr, te, r.pretrain["chance"])
            for r in runs for e, loss, tr, te in r.pretrain["history"]]
    with ctx.style():
        fig = ctx.figure(SINGLE_COLUMN_IN, 3.6)
        ax_loss, ax_acc = fig.subplots(2, 1, sharex=True)
        many = _curves(ctx, ax_loss, ax_acc, runs)
        _axes(ctx, ax_loss, ax_acc, runs[0].pretrain["chance"], many)
        p = runs[0].pretrain
        sub = "%d flights, %d with crashes left out, %d held out" % (p["flights"], p["crashed_left_out"],
                                                                     p["test_flights"])
        fig.suptitle("Discriminator pretraining" + ("\n" + sub if not many else ""))
        paths = ctx.save(fig, "pretrain")
    return paths + [ctx.csv("pretrain", HEADER, rows)]
