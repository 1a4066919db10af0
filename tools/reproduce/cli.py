"""flock-report: REPORT.md of a reproduction folder (tools/reproduce/inputs.py
has its layout)."""

import argparse
import os
import sys

from . import claims, render
from .inputs import InputError, Inputs

EXIT_OK, EXIT_RUNTIME, EXIT_BAD_INPUT = 0, 1, 2


def _parser():
    p = argparse.ArgumentParser(
        prog="flock-report",
        description="Writes REPORT.md of a `make reproduce` folder: every claim of Zheng et al. (RA-L 2020) with "
                    "the paper's number, ours and a verdict decided by the rules in tools/reproduce/rules.py.",
        epilog="The folder holds runs/{line,sine,chevron}/, eval/champions-TRAJECTORY-{index,shuffled}.json, "
               "eval/matrix-{index,shuffled}.json, meta/commit.txt and meta/command.txt. Exit codes: 0 done, "
               "1 the report could not be written, 2 a missing or damaged input (the message names it).")
    p.add_argument("folder", metavar="FOLDER", help="the reproduction folder")
    p.add_argument("--out", metavar="FILE", help="where to write the report (default FOLDER/REPORT.md)")
    return p


def write_atomically(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w", encoding="utf-8") as f:
        f.write(text)
    os.replace(tmp, path)


def main(argv=None):
    args = _parser().parse_args(argv)
    out = args.out or os.path.join(args.folder, "REPORT.md")
    try:
        inp = Inputs(args.folder)
        text = render.report(inp, claims.evaluate(inp))
    except InputError as e:
        print("flock-report: %s" % e, file=sys.stderr)
        return EXIT_BAD_INPUT
    try:
        write_atomically(out, text)
    except OSError as e:
        print("flock-report: cannot write %s (%s)" % (out, e.strerror), file=sys.stderr)
        return EXIT_RUNTIME
    print("flock-report: %s" % out)
    return EXIT_OK
