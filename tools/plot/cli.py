"""The flock-plot command line."""

import argparse
import os
import sys
import time

from .evalfile import EvalError
from .evalfile import load as load_eval
from .rundir import Run, RunError

EXIT_OK, EXIT_RUNTIME, EXIT_BAD_INPUT, EXIT_STOPPED = 0, 1, 2, 130


def _figure_names():
    # The registry lives with matplotlib-free descriptions; importing figures
    # imports NumPy only, so --help works without matplotlib.
    from .figures import FIGURES
    return FIGURES


def _listing(figures):
    return "\n".join("  %-22s %s" % (name, desc) for name, (_, desc) in figures.items())


def _parser():
    figures = _figure_names()
    listing = _listing(figures)
    epilog = (
        "figures (each NAME.png, NAME.svg and NAME.csv, the numbers drawn; some write more CSVs):\n"
        + listing + "\n\n"
        "Runs are grouped into panels by trajectory class (experiment.json flight.trajectory) and\n"
        "experiment name, in the paper's order line, sine, chevron. Runs of one experiment share a\n"
        "panel: box plots pool them (with each run's median drawn on top), lines are drawn per run.\n"
        "F and Υ are drawn on a symlog axis (linear in [-1, 1]); values above 1e4 (failed flights\n"
        "score 1e9) are drawn at 1e4 and the axis label says so; the CSVs keep the true values.\n"
        "A figure the runs cannot support yet (e.g. champions before a run finishes) is skipped\n"
        "with a one-line note.\n\n"
        "The supplementary SM2 (generalisation) and SM3 (noise) figures are drawn from flock-eval's\n"
        "JSON reports given with --eval (matrix and champions reports); with --eval alone (no\n"
        "RUN_DIR) only those are drawn. Their CSVs hold the reports' numbers, one row per verdict.\n\n"
        "exit codes: 0 done (figures the runs cannot support are skipped), 1 matplotlib missing or\n"
        "an output file could not be written, 2 bad command line or a missing or damaged file in a\n"
        "run directory or --eval report (the message names it), 130 stopped (Ctrl-C during --follow).")
    p = argparse.ArgumentParser(
        prog="flock-plot",
        usage="flock-plot RUN_DIR... [--eval FILE.json]... [--out DIR] [--figure NAME]... [--dpi N]\n"
              "       flock-plot --eval FILE.json... --out DIR\n"
              "       flock-plot --follow RUN_DIR [RUN_DIR...] [--out DIR] [--interval S]\n"
              "       flock-plot --list",
        description="Draws the paper's figures (Zheng et al., RA-L 2020) from privflock run directories "
                    "alone, as PNG and SVG, each with a CSV of the numbers it draws.",
        epilog=epilog, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="*", metavar="RUN_DIR", help="run directories (flock-coordinator --out)")
    p.add_argument("--out", metavar="DIR",
                   help="folder for the figures (created if needed); default RUN_DIR/figures when one run is "
                        "given (or followed)")
    p.add_argument("--eval", action="append", default=[], metavar="FILE.json", dest="evals",
                   help="a flock-eval JSON report (champions or matrix) for the SM2 and SM3 figures; repeatable")
    p.add_argument("--figure", action="append", metavar="NAME", choices=list(figures),
                   help="draw only this figure; repeatable (default: every figure the runs support)")
    p.add_argument("--follow", metavar="RUN_DIR",
                   help="redraw the figures whenever a generation lands in RUN_DIR/generations.jsonl (polled); "
                        "waits for the run to start, exits 0 once summary.json appears and the last figures "
                        "are drawn, or 130 on Ctrl-C. Other RUN_DIRs are drawn alongside")
    p.add_argument("--interval", metavar="S", type=float, default=2.0,
                   help="with --follow: seconds between polls (default 2)")
    p.add_argument("--dpi", metavar="N", type=int, default=300, help="PNG resolution (default 300)")
    p.add_argument("--list", action="store_true", help="list the figure names and what each draws, then exit")
    return p


def _labels(runs):
    """Run labels (folder names), made unique with their parent folder."""
    def base(r, depth):
        parts = os.path.abspath(r.path).split(os.sep)
        return "/".join(parts[-depth:])
    for depth in (1, 2, 3):
        labels = [base(r, depth) for r in runs]
        if len(set(labels)) == len(labels):
            break
    seen = {}
    for r, label in zip(runs, labels):
        seen[label] = seen.get(label, 0) + 1
        r.label = label if seen[label] == 1 else "%s#%d" % (label, seen[label])


def _flatten(obj, prefix=""):
    if isinstance(obj, dict):
        out = {}
        for k, v in obj.items():
            out.update(_flatten(v, prefix + k + "."))
        return out
    return {prefix[:-1]: obj}


# Settings that may differ between runs of one experiment.
_PER_RUN_KEYS = ("seed", "cluster.")


def _compare_settings(runs):
    """A note for runs that share an experiment name but not its settings
    (other than the seed and the cluster section): they are pooled anyway."""
    groups = {}
    for r in runs:
        groups.setdefault((r.trajectory, r.name), []).append(r)
    for group in groups.values():
        first = _flatten(group[0].experiment)
        for r in group[1:]:
            other = _flatten(r.experiment)
            diff = sorted(k for k in set(first) | set(other)
                          if first.get(k) != other.get(k) and not any(k == p or k.startswith(p)
                                                                        for p in _PER_RUN_KEYS))
            if diff:
                shown = ", ".join("%s (%s: %s, %s: %s)" % (k, group[0].label, first.get(k), r.label, other.get(k))
                                  for k in diff[:3])
                r.notes.append("runs %s and %s share the experiment name %s but differ in %s%s; they are drawn "
                               "as one experiment" % (group[0].label, r.label, r.name, shown,
                                                      " and %d more" % (len(diff) - 3) if len(diff) > 3 else ""))


def _load(paths, names):
    from .figures import NEEDS_CHAMPIONS
    need_champions = any(n in NEEDS_CHAMPIONS for n in names)
    runs = [Run(p, load_champions=need_champions) for p in paths]
    _labels(runs)
    _compare_settings(runs)
    return runs


def _stderr(line):
    print(line, file=sys.stderr)


def _draw(runs, names, out, dpi, evals=(), said=print, skipped=_stderr):
    """Draws the figures; said(line) for each figure drawn (its files),
    skipped(line) for each the runs cannot support. Returns how many were drawn."""
    from .figures import FIGURES, Context, Skip
    ctx = Context(runs, out, dpi, evals)
    drawn = 0
    for name in names:
        try:
            paths = FIGURES[name][0](ctx)
        except Skip as e:
            skipped("flock-plot: skipping %s: %s" % (name, e))
            continue
        drawn += 1
        said("%s: %s" % (name, ", ".join(os.path.relpath(p) if not os.path.isabs(out) else p for p in paths)))
    return drawn


def _check_matplotlib():
    try:
        import matplotlib  # noqa: F401
        import numpy  # noqa: F401
    except ImportError as e:
        print("flock-plot: needs python3-matplotlib and python3-numpy (deploy/install-deps.sh installs them): %s"
              % e, file=sys.stderr)
        sys.exit(EXIT_RUNTIME)


def _make_out(out):
    try:
        os.makedirs(out, exist_ok=True)
    except OSError as e:
        print("flock-plot: cannot create the output folder %s (%s)" % (out, e.strerror), file=sys.stderr)
        sys.exit(EXIT_BAD_INPUT)


def _notes(runs, seen):
    for r in runs:
        for n in r.notes:
            if n not in seen:
                seen.add(n)
                print("flock-plot: note: " + n, file=sys.stderr)


def main(argv=None):
    try:
        import numpy  # noqa: F401  (figures.py needs it even for --help)
    except ImportError:
        print("flock-plot: needs python3-numpy (deploy/install-deps.sh installs it)", file=sys.stderr)
        return EXIT_RUNTIME
    parser = _parser()
    args = parser.parse_args(argv)
    from .figures import FIGURES
    if args.list:
        print(_listing(FIGURES))
        return EXIT_OK
    paths = list(dict.fromkeys(args.runs + ([args.follow] if args.follow else [])))
    names = _names(parser, args, paths, FIGURES)
    if args.interval <= 0:
        parser.error("--interval must be positive")
    if not 30 <= args.dpi <= 1200:
        parser.error("--dpi must be in [30, 1200]")
    out = args.out
    if out is None:
        if len(paths) != 1:
            parser.error("--out DIR is needed with several run directories or with --eval alone")
        out = os.path.join(paths[0], "figures")
    try:
        if args.follow:
            return _follow(args, paths, names, out)
        runs = _load(paths, names)
        evals = [load_eval(p) for p in args.evals]
        _check_matplotlib()
        _make_out(out)
        _notes(runs, set())
        _draw(runs, names, out, args.dpi, evals)
        return EXIT_OK
    except (RunError, EvalError) as e:
        print("flock-plot: %s" % e, file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as e:
        print("flock-plot: cannot write %s (%s)" % (e.filename or out, e.strerror), file=sys.stderr)
        return EXIT_RUNTIME


def _names(parser, args, paths, figures):
    """The figures to draw: those asked for, else every one the inputs feed
    (the flock-eval figures only with --eval; only those without a RUN_DIR)."""
    from .figures import EVAL_FIGURES
    if not paths and not args.evals:
        parser.error("give at least one RUN_DIR (or --follow RUN_DIR, or --eval FILE.json)")
    if args.figure:
        names = list(dict.fromkeys(args.figure))
        if not paths and any(n not in EVAL_FIGURES for n in names):
            parser.error("figure %s needs a RUN_DIR" % next(n for n in names if n not in EVAL_FIGURES))
        return names
    if not paths:
        return list(EVAL_FIGURES)
    return [n for n in figures if args.evals or n not in EVAL_FIGURES]


def _progress(run):
    if not run.generations:
        return "no generation yet (pretraining)"
    return "generation %d of %d" % (len(run.generations) - 1, run.generations_planned)


def _follow(args, paths, names, out):
    """Redraws when generations.jsonl grows; ends once summary.json exists."""
    target = args.follow
    evals = [load_eval(p) for p in args.evals]
    _check_matplotlib()
    seen_notes = set()
    last = None
    waiting = False
    try:
        while True:
            gens = os.path.join(target, "generations.jsonl")
            if not os.path.exists(gens):
                if not waiting:
                    print("flock-plot: waiting for %s's first generation (no generations.jsonl yet)" % target,
                          file=sys.stderr)
                    waiting = True
                time.sleep(args.interval)
                continue
            finished = os.path.exists(os.path.join(target, "summary.json"))
            key = (os.path.getsize(gens) if os.path.exists(gens) else -1, finished)
            if key != last:
                runs = _load(paths, names)
                _notes(runs, seen_notes)
                _make_out(out)
                followed = runs[paths.index(target)]
                # Skipped figures are named once, on the last drawing.
                drawn = _draw(runs, names, out, args.dpi, evals, said=lambda _line: None,
                              skipped=_stderr if followed.finished else (lambda _line: None))
                print("flock-plot: %s: %s%s, %d figures in %s" % (followed.label, _progress(followed),
                      " (finished)" if followed.finished else "", drawn, out), flush=True)
                last = key
                if followed.finished:
                    return EXIT_OK
            time.sleep(args.interval)
    except KeyboardInterrupt:
        print("flock-plot: stopped", file=sys.stderr)
        return EXIT_STOPPED
