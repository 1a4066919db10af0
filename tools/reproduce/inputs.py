"""The reproduction folder `make reproduce` fills (tools/reproduce/reproduce.sh)
and the report reads:

    runs/{line,sine,chevron}/                  flock-coordinator run directories
    eval/champions-TRAJECTORY-ORDER.json       flock-eval champions, ORDER index and shuffled
    eval/matrix-ORDER.json                     flock-eval matrix over the three runs
    meta/commit.txt, meta/command.txt          git describe and the command, captured once
    figures/                                   flock-plot's figures

A missing or damaged input raises InputError naming the file."""

import json
import os

from plot.evalfile import ChampionsReport, EvalError, MatrixReport
from plot.evalfile import load as load_eval
from plot.rundir import Run, RunError

TRAJECTORIES = ("line", "sine", "chevron")
ORDERS = ("index", "shuffled")


class InputError(Exception):
    """An input of the report is missing or damaged; the message names it."""


def run_dir(out, trajectory):
    return os.path.join(out, "runs", trajectory)


def champions_path(out, trajectory, order):
    return os.path.join(out, "eval", "champions-%s-%s.json" % (trajectory, order))


def matrix_path(out, order):
    return os.path.join(out, "eval", "matrix-%s.json" % order)


def meta_path(out, name):
    return os.path.join(out, "meta", name)


def _read_text(path):
    try:
        with open(path, encoding="utf-8") as f:
            return f.read().strip()
    except FileNotFoundError:
        raise InputError("%s: missing" % path) from None
    except (OSError, UnicodeDecodeError) as e:
        raise InputError("%s: cannot read (%s)" % (path, getattr(e, "strerror", None) or e)) from None


def _read_object(path):
    text = _read_text(path)
    try:
        obj = json.loads(text)
    except ValueError as e:
        raise InputError("%s: damaged (not JSON: %s)" % (path, e)) from None
    if not isinstance(obj, dict):
        raise InputError("%s: damaged (not a JSON object)" % path)
    return obj


class RunInputs:
    """One run directory: the validated Run (plot.rundir), its pretrain.json
    and summary.json as read."""

    def __init__(self, path):
        for name in ("experiment.json", "generations.jsonl", "flights.jsonl", "pretrain.json", "summary.json"):
            if not os.path.exists(os.path.join(path, name)):
                raise InputError("%s: missing" % os.path.join(path, name))
        try:
            self.run = Run(path, load_champions=False)
        except RunError as e:
            raise InputError(str(e)) from None
        self.pretrain = _read_object(os.path.join(path, "pretrain.json"))
        self.summary = _read_object(os.path.join(path, "summary.json"))
        if self.run.trajectory not in TRAJECTORIES:
            raise InputError("%s: flight.trajectory is %s, expected one of %s"
                             % (os.path.join(path, "experiment.json"), self.run.trajectory, ", ".join(TRAJECTORIES)))


def _eval(path, kind):
    try:
        rep = load_eval(path)
    except EvalError as e:
        raise InputError(str(e)) from None
    if not isinstance(rep, kind):
        raise InputError("%s: expected a flock-eval %s report" % (path, kind.__name__.replace("Report", "").lower()))
    return rep


class Inputs:
    """Everything the report reads from the folder `out`: runs
    (trajectory -> RunInputs), champions ((trajectory, order) -> report),
    matrix (order -> report), commit and command (strings)."""

    def __init__(self, out):
        self.out = out
        if not os.path.isdir(out):
            raise InputError("%s: no such folder" % out)
        self.commit = _read_text(meta_path(out, "commit.txt"))
        self.command = _read_text(meta_path(out, "command.txt"))
        self.runs = {t: RunInputs(run_dir(out, t)) for t in TRAJECTORIES}
        for t, r in self.runs.items():
            if r.run.trajectory != t:
                raise InputError("%s: flight.trajectory is %s, but the folder is runs/%s"
                                 % (os.path.join(run_dir(out, t), "experiment.json"), r.run.trajectory, t))
        self.champions = {(t, o): _eval(champions_path(out, t, o), ChampionsReport)
                          for t in TRAJECTORIES for o in ORDERS}
        self.matrix = {o: _eval(matrix_path(out, o), MatrixReport) for o in ORDERS}
