"""REPORT.md: a header (commit, command, inputs), the claims table, the
notes, the rules, the figures. Deterministic: a function of the inputs
alone (no clock, paths relative to the folder)."""

import os

from . import rules
from .inputs import ORDERS, TRAJECTORIES


def _cell(text):
    return str(text).replace("|", "\\|").replace("\n", " ")


def header(inp):
    lines = ["# privflock: reproducing Zheng et al., RA-L 2020", "",
             "Commit `%s`, made by `%s`." % (inp.commit, inp.command), "",
             "| run | experiment | seed | population | generations | pretraining flights | flights flown |",
             "|---|---|---|---|---|---|---|"]
    for t in TRAJECTORIES:
        r = inp.runs[t]
        e = r.run.experiment
        lines.append("| runs/%s | %s | %s | %s | %d | %s | %s |" % (
            t, r.run.name, e.get("seed"), e.get("ga", {}).get("population"), len(r.run.generations) - 1,
            e.get("pretrain", {}).get("flights"), r.summary.get("flights_done")))
    c = inp.champions[("line", "index")]
    m = inp.matrix["index"]
    noise = sorted({s2 for rep in inp.champions.values() for ctl in rep.controllers.values()
                    for s2, _ in ctl.observations})
    lines += ["", "flock-eval: `champions` on each run (%d fresh flights per controller, leader from the genes, "
                  "seed %s, σ² %s m², orders %s) and `matrix` over the three runs (%d flights per champion, "
                  "both orders); reports in `eval/`." % (c.flights, c.seed, ", ".join("%g" % s for s in noise),
                                                         " and ".join(ORDERS), m.flights), ""]
    return lines


def claims_table(claims):
    lines = ["## Claims", "", "| # | claim | paper | ours | verdict |", "|---|---|---|---|---|"]
    for c in claims:
        lines.append("| %d | %s | %s | %s | **%s** |" % (c.number, _cell(c.text), _cell(c.paper), _cell(c.ours),
                                                         c.verdict))
    return lines + [""]


def notes(claims):
    lines = ["## Notes", ""]
    items = [(c.number, n) for c in claims for n in c.notes]
    if not items:
        return lines + ["None.", ""]
    return lines + ["- (%d) %s" % (k, n) for k, n in items] + [""]


def rules_section():
    lines = ["## Rules", "", "Each verdict follows from the numbers by these rules (tools/reproduce/rules.py); "
             "intervals are 95 % Wilson intervals over windows, optimistic since a flight's windows are not "
             "independent.", ""]
    return lines + ["%d. %s" % (k, text) for k, text in rules.RULES] + [""]


def figures(inp):
    folder = os.path.join(inp.out, "figures")
    names = sorted(f for f in os.listdir(folder) if f.endswith(".png")) if os.path.isdir(folder) else []
    lines = ["## Figures", ""]
    if not names:
        return lines + ["None drawn.", ""]
    return lines + ["- [%s](figures/%s)" % (n[:-4], n) for n in names] + [""]


def report(inp, claims):
    return "\n".join(header(inp) + claims_table(claims) + notes(claims) + rules_section() + figures(inp))
