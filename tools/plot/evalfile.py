"""Reading flock-eval's JSON reports (README "flock-eval"): `champions`
(one run's controllers re-flown, per noise level and adversary) and `matrix`
(the generalisation tables). Only the keys the figures and the reproduction
report read are checked; a missing or damaged file raises EvalError naming
it (and the key)."""

import json
import math

ADVERSARIES = ("final", "pretrained", "retrained")


class EvalError(Exception):
    """A flock-eval report is missing or damaged; the message names it."""


class Verdict:
    """One adversary's tally on a set of windows (null in the report: None)."""

    __slots__ = ("accuracy", "correct", "windows", "flights", "lo", "hi", "chance", "mean_P", "majority")

    def row(self):
        return (self.accuracy, self.correct, self.windows, self.flights, self.lo, self.hi, self.chance,
                self.mean_P)


VERDICT_FIELDS = ("accuracy", "correct", "windows", "flights", "wilson_lo", "wilson_hi", "chance", "mean_P")


def _fail(path, msg):
    raise EvalError("%s: %s" % (path, msg))


def _get(path, obj, key, kind, ctx):
    label = ctx + "." + key if ctx else key
    if not isinstance(obj, dict) or key not in obj:
        _fail(path, "missing key '%s'" % label)
    v = obj[key]
    ok = {"num": isinstance(v, (int, float)) and not isinstance(v, bool),
          "int": isinstance(v, int) and not isinstance(v, bool),
          "str": isinstance(v, str), "list": isinstance(v, list), "dict": isinstance(v, dict)}[kind]
    if not ok:
        _fail(path, "'%s' has the wrong type (%s)" % (label, json.dumps(v)[:60]))
    return v


def _verdict(path, obj, ctx):
    if obj is None:
        return None
    v = Verdict()
    v.accuracy = float(_get(path, obj, "accuracy", "num", ctx))
    v.correct = _get(path, obj, "correct", "int", ctx)
    v.windows = _get(path, obj, "windows", "int", ctx)
    v.flights = _get(path, obj, "flights", "int", ctx)
    w = _get(path, obj, "wilson95", "list", ctx)
    if len(w) != 2:
        _fail(path, "'%s.wilson95' should be two numbers" % ctx)
    v.lo, v.hi = float(w[0]), float(w[1])
    v.chance = float(_get(path, obj, "chance", "num", ctx))
    mp = obj.get("mean_P")
    v.mean_P = float(mp) if isinstance(mp, (int, float)) else math.nan
    mb = obj.get("majority_baseline")
    v.majority = float(mb) if isinstance(mb, (int, float)) else None
    return v


def read_json(path):
    try:
        with open(path, "rb") as f:
            data = f.read()
    except FileNotFoundError:
        raise EvalError("%s: missing" % path) from None
    except OSError as e:
        raise EvalError("%s: cannot read (%s)" % (path, e.strerror)) from None
    try:
        obj = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as e:
        raise EvalError("%s: damaged (not JSON: %s)" % (path, e)) from None
    if not isinstance(obj, dict):
        _fail(path, "damaged (not a JSON object)")
    return obj


class Controller:
    """One re-flown controller of a champions report."""

    __slots__ = ("role", "F_median", "F_q25", "F_q75", "below_kappa", "flights", "crashed_flights", "leaders",
                 "observations")  # observations: [(σ², {adversary: Verdict or None})]


class ChampionsReport:
    """`flock-eval champions`: path, run, trajectory, experiment, order,
    leader, flights, chance, controllers (role -> Controller)."""

    def __init__(self, path, obj):
        self.path = path
        if _get(path, obj, "command", "str", "") != "champions":
            _fail(path, "not a flock-eval champions report (command is %s)" % json.dumps(obj.get("command")))
        self.run = _get(path, obj, "run", "str", "")
        self.trajectory = _get(path, obj, "trajectory", "str", "")
        self.experiment = _get(path, obj, "experiment", "str", "")
        self.chance = float(_get(path, obj, "chance", "num", ""))
        s = _get(path, obj, "settings", "dict", "")
        self.order = _get(path, s, "order", "str", "settings")
        self.leader = _get(path, s, "leader", "str", "settings")
        self.flights = _get(path, s, "flights", "int", "settings")
        self.seed = s.get("seed")
        self.controllers = {}
        for k, c in enumerate(_get(path, obj, "controllers", "list", "")):
            ctl = self._controller(c, "controllers[%d]" % k)
            self.controllers[ctl.role] = ctl

    def _controller(self, c, ctx):
        p = self.path
        ctl = Controller()
        ctl.role = _get(p, c, "role", "str", ctx)
        fl = _get(p, c, "flocking", "dict", ctx)
        F = _get(p, fl, "F", "dict", ctx + ".flocking")
        ctl.F_median, ctl.F_q25, ctl.F_q75 = (_num(F.get(k)) for k in ("median", "q25", "q75"))
        ctl.below_kappa = _get(p, F, "below_kappa", "int", ctx + ".flocking.F")
        ctl.flights = _get(p, fl, "flights", "int", ctx + ".flocking")
        ctl.crashed_flights = _get(p, fl, "crashed_flights", "int", ctx + ".flocking")
        ctl.leaders = {int(k): v for k, v in _get(p, fl, "leaders", "dict", ctx + ".flocking").items()}
        ctl.observations = []
        for j, o in enumerate(_get(p, c, "observations", "list", ctx)):
            octx = "%s.observations[%d]" % (ctx, j)
            s2 = float(_get(p, o, "noise_variance", "num", octx))
            ctl.observations.append((s2, {a: _verdict(p, o.get(a), octx + "." + a) for a in ADVERSARIES}))
        return ctl

    def at(self, role, noise_variance, adversary):
        """The Verdict of `adversary` on `role`'s flights at σ², or None."""
        ctl = self.controllers.get(role)
        for s2, verdicts in ctl.observations if ctl else ():
            if s2 == noise_variance:
                return verdicts.get(adversary)
        return None


class MatrixReport:
    """`flock-eval matrix`: path, order, flights, chance, discriminators
    (names), flight_sets (names), leaders (flight set -> {leader: flights}),
    tables: [(σ², [[Verdict]] discriminator × flight set)]."""

    def __init__(self, path, obj):
        self.path = path
        if _get(path, obj, "command", "str", "") != "matrix":
            _fail(path, "not a flock-eval matrix report (command is %s)" % json.dumps(obj.get("command")))
        self.chance = float(_get(path, obj, "chance", "num", ""))
        s = _get(path, obj, "settings", "dict", "")
        self.order = _get(path, s, "order", "str", "settings")
        self.flights = _get(path, s, "flights", "int", "settings")
        self.discriminators = [_get(path, d, "name", "str", "discriminators[%d]" % k)
                               for k, d in enumerate(_get(path, obj, "discriminators", "list", ""))]
        sets = _get(path, obj, "flight_sets", "list", "")
        self.flight_sets = [_get(path, f, "name", "str", "flight_sets[%d]" % k) for k, f in enumerate(sets)]
        self.leaders = {}
        for k, f in enumerate(sets):
            fl = _get(path, f, "flocking", "dict", "flight_sets[%d]" % k)
            self.leaders[self.flight_sets[k]] = {int(a): b for a, b in fl.get("leaders", {}).items()}
        self.tables = [self._table(t, "tables[%d]" % k) for k, t in enumerate(_get(path, obj, "tables", "list", ""))]

    def _table(self, t, ctx):
        s2 = float(_get(self.path, t, "noise_variance", "num", ctx))
        cells = _get(self.path, t, "cells", "list", ctx)
        if len(cells) != len(self.discriminators) or any(
                not isinstance(r, list) or len(r) != len(self.flight_sets) for r in cells):
            _fail(self.path, "'%s.cells' should be %d rows of %d" % (ctx, len(self.discriminators),
                                                                     len(self.flight_sets)))
        return s2, [[_verdict(self.path, c, "%s.cells[%d][%d]" % (ctx, i, j)) for j, c in enumerate(row)]
                    for i, row in enumerate(cells)]

    def cell(self, noise_variance, discriminator, flight_set):
        """The Verdict of `discriminator` on `flight_set`'s flights at σ², or None."""
        if discriminator not in self.discriminators or flight_set not in self.flight_sets:
            return None
        for s2, cells in self.tables:
            if s2 == noise_variance:
                return cells[self.discriminators.index(discriminator)][self.flight_sets.index(flight_set)]
        return None


def _num(v):
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else math.nan


def load(path):
    """A champions or matrix report, by its `command`."""
    obj = read_json(path)
    command = obj.get("command")
    if command == "champions":
        return ChampionsReport(path, obj)
    if command == "matrix":
        return MatrixReport(path, obj)
    _fail(path, "not a flock-eval report (its 'command' should be champions or matrix, got %s)"
          % json.dumps(command)[:40])
