"""The paper's claims, each turned into evidence from the inputs (run
directories and flock-eval reports) and a verdict by its rule (rules.py).
Every number shown is a held-out or fresh-flight number unless it says
otherwise; notes are added by conditions on the evidence, never by hand."""

import math

import numpy as np

from . import rules
from .inputs import TRAJECTORIES

MIN_Y, MIN_F = "min_Y", "min_F"
# A note says the leader's slot explains an index-order accuracy when the
# shuffled order's is more than this much lower.
SLOT_DROP = 0.2


class Claim:
    def __init__(self, number, text, paper):
        self.number, self.text, self.paper = number, text, paper
        self.ours, self.verdict, self.notes = "", rules.FAILS, []


def pct(a):
    return "–" if a is None or math.isnan(a) else "%.1f %%" % (100 * a)


def ci(lo, hi):
    return "[%.1f–%.1f]" % (100 * lo, 100 * hi)


def tally_text(k, n, flights=None):
    lo, hi = rules.wilson(k, n)
    return "%s %s n=%d%s" % (pct(k / n if n else math.nan), ci(lo, hi), n,
                             " (%d flights)" % flights if flights is not None else "")


def verdict_text(v):
    return "–" if v is None else "%s %s n=%d (%d flights)" % (pct(v.accuracy), ci(v.lo, v.hi), v.windows, v.flights)


def fnum(v):
    return "%.3g" % v


# --- 1: pretraining


def claim_pretrain(inp):
    c = Claim(1, "The pretrained discriminator names the leader of held-out flights", "86.9 % held-out accuracy")
    per_run = []
    for t in TRAJECTORIES:
        p = inp.runs[t].pretrain
        acc, n = float(p["test_accuracy"]), int(p["test_windows"])
        per_run.append((t, acc, n, int(p.get("test_flights", 0))))
    groups = {}
    for t, acc, n, fl in per_run:
        groups.setdefault((acc, n, fl), []).append(t)
    parts = ["%s: %s" % (", ".join(ts), tally_text(round(acc * n), n, fl)) for (acc, n, fl), ts in groups.items()]
    c.ours = "; ".join(parts) + " (chance %s)" % pct(inp.runs["line"].run.chance)
    if len(groups) == 1 and len(per_run) > 1:
        c.ours += "; identical in every run (same seed and pretraining settings)"
    c.verdict = rules.rule_pretrain([acc for _, acc, _, _ in per_run])
    if all(acc > rules.PAPER_PRETRAIN_ACCURACY + rules.PRETRAIN_TOLERANCE for _, acc, _, _ in per_run):
        c.notes.append("Ours is more than %g points above the paper's; our flights are simulated in Bullet, "
                       "not AirSim, and pretraining leaves flights with crashes out of training and test."
                       % (100 * rules.PRETRAIN_TOLERANCE))
    return c


# --- 2: F ≤ κ within 10 generations


def first_good_generation(run):
    """The first generation with an ok flight of F ≤ κ (the min-F champion's
    F ≤ κ from then on), or None."""
    good = [f.generation for f in run.flights.values() if f.ok and math.isfinite(f.F) and f.F <= run.kappa]
    return min(good) if good else None


def claim_fast_flocking(inp):
    c = Claim(2, "The GA finds controllers that flock well (F ≤ κ) within 10 generations",
              "F ≤ κ within 10 generations")
    firsts, parts = [], []
    for t in TRAJECTORIES:
        run = inp.runs[t].run
        g = first_good_generation(run)
        firsts.append(g)
        fresh = inp.champions[(t, "index")].controllers.get(MIN_F)
        fresh_text = "" if fresh is None else "; min-F champion on fresh flights: median F %s, F ≤ κ in %d/%d" % (
            fnum(fresh.F_median), fresh.below_kappa, fresh.flights)
        parts.append("%s: %s (of %d)%s" % (t, "never" if g is None else "generation %d" % g,
                                           len(run.generations) - 1, fresh_text))
        if g is not None and fresh is not None and fresh.F_median > run.kappa:
            c.notes.append("%s: the recorded F ≤ κ does not survive fresh seeds (%d/%d fresh flights F ≤ κ): "
                           "the GA's minimum over noisy flights is an optimistic estimate."
                           % (t, fresh.below_kappa, fresh.flights))
    c.ours = "; ".join(parts) + " (κ = %g)" % inp.runs["line"].run.kappa
    c.verdict = rules.rule_fast_flocking(firsts)
    never = [t for t, g in zip(TRAJECTORIES, firsts) if g is None]
    if never:
        c.notes.append("%s never reached F ≤ κ: with the crash model, the paper's population of 10 often does not "
                       "for line and chevron (docs/experiment-file.md \"ga\": a population of 30 does)."
                       % " and ".join(never))
    return c


# --- 3: private and efficient flocking


def claim_private_efficient(inp):
    c = Claim(3, "Co-optimisation gives controllers that flock well and hide the leader",
              "min-Υ champions with F ≤ κ and the discriminator near chance (qualitative)")
    runs, parts = [], []
    for t in TRAJECTORIES:
        kappa = inp.runs[t].run.kappa
        rep = inp.champions[(t, "index")]
        ctl = rep.controllers.get(MIN_Y)
        v = rep.at(MIN_Y, 0.0, "final")
        if ctl is None or v is None:
            parts.append("%s: no min-Υ verdict" % t)
            runs.append((math.inf, kappa, 1.0, rep.chance))
            continue
        runs.append((ctl.F_median, kappa, v.accuracy, rep.chance))
        parts.append("%s: median F %s (F ≤ κ in %d/%d), final D %s" % (t, fnum(ctl.F_median), ctl.below_kappa,
                                                                       ctl.flights, verdict_text(v)))
        _slot_note(c, inp, t, v)
    c.ours = "; ".join(parts) + " (index order, σ² = 0, chance %s)" % pct(runs[0][3])
    c.verdict = rules.rule_private_efficient(runs)
    return c


def _slot_note(c, inp, t, index_verdict):
    """A note when the index-order accuracy is above the private bound but
    the shuffled order's is not (the leader's fixed slot gives it away)."""
    rep = inp.champions[(t, "shuffled")]
    sv = rep.at(MIN_Y, 0.0, "final")
    rv = rep.at(MIN_Y, 0.0, "retrained")
    if sv is None or rules.is_private(index_verdict.accuracy, rep.chance):
        return
    if sv.accuracy >= index_verdict.accuracy - SLOT_DROP:
        return
    text = ("%s: the final discriminator scores %s in index order but %s in shuffled order: much of its accuracy "
            "comes from the leader's fixed slot (every fresh flight of a champion has the same leader)"
            % (t, pct(index_verdict.accuracy), pct(sv.accuracy)))
    if rv is not None and not rules.is_private(rv.accuracy, rep.chance):
        text += "; yet an adversary retrained on shuffled windows names the leader from its motion in %s of its windows" % pct(
            rv.accuracy)
    elif rv is not None:
        text += ", and an adversary retrained on shuffled windows does no better (%s)" % pct(rv.accuracy)
    c.notes.append(text + ".")


# --- 4: P converges slower than F


def _population_median(gen, index):
    vals = [p[index] for p in gen.population if math.isfinite(p[index])]
    return float(np.median(vals)) if vals else math.nan


def settling(run):
    """(F's settling generation, P's) of the population medians."""
    F = [_population_median(g, 1) for g in run.generations]
    P = [_population_median(g, 2) for g in run.generations]
    F = [rules.symlog10(v) if not math.isnan(v) else v for v in F]
    return rules.settle_generation(F), rules.settle_generation(P)


def claim_p_slower(inp):
    c = Claim(4, "Privacy (P) converges more slowly than flocking (F)", "qualitative (Figs. 3 and 5)")
    pairs = [settling(inp.runs[t].run) for t in TRAJECTORIES]
    c.ours = "; ".join("%s: F settles at generation %s, P at %s" % (t, f, p)
                       for t, (f, p) in zip(TRAJECTORIES, pairs)) + " (population medians, records)"
    c.verdict = rules.rule_p_slower(pairs)
    return c


# --- 5: sine is harder for the discriminator


def held_out_tally(run):
    """(correct, windows) of the online discriminator's held-out verdicts,
    generations 1..G."""
    k = n = 0
    for g in run.generations[1:]:
        if g.held_out_windows and math.isfinite(g.held_out_accuracy):
            k += round(g.held_out_accuracy * g.held_out_windows)
            n += g.held_out_windows
    return k, n


def first_reaching(run, level=0.9):
    return next((g.generation for g in run.generations[1:] if g.held_out_windows and g.held_out_accuracy >= level),
                None)


def claim_sine_harder(inp):
    c = Claim(5, "Sine is the hardest class for the discriminator (it learns it more slowly)",
              "qualitative (Fig. 5)")
    tallies = {t: held_out_tally(inp.runs[t].run) for t in TRAJECTORIES}
    c.ours = "; ".join("%s: %s, ≥ 90 %% first at generation %s" % (t, tally_text(*tallies[t]),
                                                                   first_reaching(inp.runs[t].run))
                       for t in TRAJECTORIES) + " (held-out windows of each generation's new flights, pooled)"
    c.verdict = rules.rule_sine_harder(tallies)
    shuffled = {t: inp.champions[(t, "shuffled")].at(MIN_Y, 0.0, "final") for t in TRAJECTORIES}
    if all(v is not None for v in shuffled.values()) and all(
            shuffled["sine"].accuracy > shuffled[t].accuracy for t in ("line", "chevron")):
        c.notes.append("In shuffled order (fresh flights of the min-Υ champions) the final discriminator does "
                       "best on sine (%s; line %s, chevron %s): the line and chevron discriminators' high index-"
                       "order accuracy rests on the leader's slot, sine's more on motion."
                       % tuple(pct(shuffled[t].accuracy) for t in ("sine", "line", "chevron")))
    return c


# --- 6: generalisation between line and chevron


def claim_generalise(inp):
    c = Claim(6, "The line and chevron discriminators generalise to each other's flights",
              "qualitative (SM2)")
    m = inp.matrix["index"]
    cells = {(d, f): m.cell(0.0, d, f) for d in ("D_line", "D_chevron", "D_sine") for f in TRAJECTORIES}
    need = [("D_line", "chevron"), ("D_chevron", "chevron"), ("D_chevron", "line"), ("D_line", "line")]
    if any(cells[k] is None for k in need):
        c.ours = "the matrix report lacks D_line or D_chevron at σ² = 0"
        return c
    acc = {k: v.accuracy for k, v in cells.items() if v is not None}
    c.ours = "D_line on chevron %s (D_chevron: %s); D_chevron on line %s (D_line: %s) (index order, σ² = 0)" % (
        verdict_text(cells[("D_line", "chevron")]), pct(acc[("D_chevron", "chevron")]),
        verdict_text(cells[("D_chevron", "line")]), pct(acc[("D_line", "line")]))
    c.verdict = rules.rule_generalise(acc[("D_line", "chevron")], acc[("D_chevron", "chevron")],
                                      acc[("D_chevron", "line")], acc[("D_line", "line")], m.chance)
    _generalise_notes(c, inp, m)
    return c


def _leader(m, flight_set):
    leaders = m.leaders.get(flight_set, {})
    return max(leaders, key=leaders.get) if leaders else None


def _generalise_notes(c, inp, m):
    s = inp.matrix["shuffled"]
    cross = [s.cell(0.0, "D_line", "chevron"), s.cell(0.0, "D_chevron", "line")]
    if c.verdict != rules.FAILS and all(v is not None and rules.is_private(v.accuracy, s.chance) for v in cross):
        c.notes.append("In shuffled order the cross accuracies fall to %s and %s (at most %g × chance): the index-order "
                       "generalisation comes from the champions sharing the leader's slot (line's leader robot %s, "
                       "chevron's %s), not from a shared motion cue."
                       % (pct(cross[0].accuracy), pct(cross[1].accuracy), rules.PRIVATE_FACTOR, _leader(m, "line"),
                          _leader(m, "chevron")))


# --- 7: noise


def noise_tallies(rep):
    ctl = rep.controllers.get(MIN_Y)
    return {} if ctl is None else {s2: (v["final"].correct, v["final"].windows)
                                   for s2, v in ctl.observations if v.get("final") is not None}


def claim_noise(inp):
    c = Claim(7, "Observation noise σ² 0.25 and 1 m² leaves the result intact; σ² 4 m² degrades it",
              "robust at σ² 0.25 and 1, degraded at σ² 4 (SM3)")
    runs, parts = [], []
    chance = inp.champions[("line", "index")].chance
    for t in TRAJECTORIES:
        tallies = noise_tallies(inp.champions[(t, "index")])
        runs.append(tallies)
        shown = ", ".join("σ² %g: %s" % (s2, pct(k / n if n else math.nan)) for s2, (k, n) in sorted(tallies.items()))
        tag = "" if rules.noise_informative(tallies, chance) else " (near chance at σ² 0: left out)"
        parts.append("%s: %s%s" % (t, shown or "no verdicts", tag))
    c.ours = "; ".join(parts) + " (final D, min-Υ champion, index order, %d fresh flights)" % (
        inp.champions[("line", "index")].flights)
    c.verdict = rules.rule_noise(runs, chance)
    flat = [t for t, tl in zip(TRAJECTORIES, runs) if rules.noise_informative(tl, chance)
            and not rules.noise_parts(tl)[-1] and tl.get(0.0, (0, 1))[0] == tl.get(0.0, (0, 1))[1]]
    if flat:
        c.notes.append("%s: 100 %% at every σ² in index order: a fixed slot is not hidden by noise on positions."
                       % " and ".join(flat))
    return c


CLAIMS = (claim_pretrain, claim_fast_flocking, claim_private_efficient, claim_p_slower, claim_sine_harder,
          claim_generalise, claim_noise)


def evaluate(inp):
    return [f(inp) for f in CLAIMS]
