"""Reading and validating a run directory (README "The run directory").

Everything a figure reads is checked here, once, so that drawing never meets a
surprise: a missing or damaged file raises RunError with a message that names
the file (and the line, for the logs). The logs of a run still in progress
(no summary.json yet) may end in a line being written; that line is left out.
"""

import json
import math
import os

from .schema import CHAMPION_COLUMNS, CHAMPIONS, EXTRA_KEYS, GENE_COUNT, METRIC_KEYS

PHASES = ("pretrain", "initial", "evolve")


class RunError(Exception):
    """A run directory's file is missing or damaged; the message names it."""


def _is_num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _num(v):
    """A record's number (null means NaN or infinity in the records) as a float."""
    return math.nan if v is None else float(v)


class _Where:
    """Names a place in a file for error messages."""

    def __init__(self, path, line=None):
        self.path = path
        self.line = line

    def fail(self, msg):
        at = self.path if self.line is None else "%s line %d" % (self.path, self.line)
        raise RunError("%s: %s" % (at, msg))

    def get(self, obj, key, kind, ctx="", optional=False):
        """obj[key] checked to be of `kind`: 'num', 'num?' (number or null),
        'int', 'bool', 'str', 'list', 'dict'."""
        label = (ctx + "." if ctx else "") + key
        if not isinstance(obj, dict):
            self.fail("%s is not an object" % (ctx or "the record"))
        if key not in obj:
            if optional:
                return None
            self.fail("missing key '%s'" % label)
        v = obj[key]
        ok = {
            "num": _is_num(v),
            "num?": v is None or _is_num(v),
            "int": isinstance(v, int) and not isinstance(v, bool),
            "bool": isinstance(v, bool),
            "str": isinstance(v, str),
            "list": isinstance(v, list),
            "dict": isinstance(v, dict),
        }[kind]
        if not ok:
            want = {"num": "a number", "num?": "a number or null", "int": "an integer", "bool": "true or false",
                    "str": "a string", "list": "a list", "dict": "an object"}[kind]
            self.fail("'%s' should be %s, got %s" % (label, want, json.dumps(v)[:60]))
        return v


def _read_bytes(path):
    try:
        with open(path, "rb") as f:
            return f.read()
    except FileNotFoundError:
        raise RunError("%s: missing" % path) from None
    except OSError as e:
        raise RunError("%s: cannot read (%s)" % (path, e.strerror)) from None


def _read_json(path):
    data = _read_bytes(path)
    try:
        obj = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError) as e:
        raise RunError("%s: damaged (not JSON: %s)" % (path, e)) from None
    if not isinstance(obj, dict):
        raise RunError("%s: damaged (not a JSON object)" % path)
    return obj


def _read_jsonl(path, in_progress, notes):
    """The records of an append log; a cut-off last line is left out while the
    run is in progress and is damage once it has finished."""
    data = _read_bytes(path)
    lines = data.split(b"\n")
    tail = lines.pop()
    if tail.strip():
        if in_progress:
            notes.append("%s: leaving out its last line, still being written" % path)
        else:
            raise RunError("%s line %d: damaged (cut off: no newline at its end)" % (path, len(lines) + 1))
    out = []
    for n, raw in enumerate(lines, 1):
        try:
            rec = json.loads(raw.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as e:
            raise RunError("%s line %d: damaged (not JSON: %s)" % (path, n, e)) from None
        if not isinstance(rec, dict):
            raise RunError("%s line %d: damaged (not a JSON object)" % (path, n))
        out.append((n, rec))
    return out


class Flight:
    """One flight of the initial population or of evolution (flights.jsonl)."""

    __slots__ = ("task_id", "phase", "generation", "ok", "F", "P", "Y", "P_pretrained", "genes",
                 "alignment", "tracking_error", "crashed_robots", "leader_crashed", "speed", "spacing")


def _flight(w, rec, phase, task_id):
    """A flights.jsonl record of the initial population or of evolution."""
    f = Flight()
    f.task_id = task_id
    f.phase = phase
    f.generation = w.get(rec, "generation", "int")
    f.ok = w.get(rec, "status", "str") == "ok"
    f.F, f.P, f.Y = (_num(w.get(rec, k, "num?")) for k in ("F", "P", "Y"))
    # Only evolved flights of newer builds carry the pretrained discriminator's verdict.
    f.P_pretrained = _num(w.get(rec, "P_pretrained", "num?", optional=True))
    genes = w.get(rec, "genes", "list")
    if len(genes) != GENE_COUNT or not all(_is_num(x) for x in genes):
        w.fail("damaged ('genes' should be %d numbers)" % GENE_COUNT)
    f.genes = tuple(float(x) for x in genes)
    f.alignment = f.tracking_error = f.speed = f.spacing = math.nan
    f.crashed_robots, f.leader_crashed = 0, False
    if f.ok:
        m = w.get(rec, "metrics", "dict")
        ex = w.get(rec, "extras", "dict")
        f.alignment, f.tracking_error = (_num(w.get(m, k, "num?", "metrics")) for k in METRIC_KEYS)
        f.crashed_robots = w.get(ex, EXTRA_KEYS[0], "int", "extras")
        f.leader_crashed = w.get(ex, EXTRA_KEYS[1], "bool", "extras")
        f.speed = _num(w.get(ex, EXTRA_KEYS[2], "num?", "extras"))
        f.spacing = _num(w.get(ex, EXTRA_KEYS[3], "num?", "extras"))
    return f


class Generation:
    """One line of generations.jsonl, the fields the figures read."""

    __slots__ = ("generation", "population", "offspring", "train_accuracy", "held_out_accuracy",
                 "held_out_windows", "chance", "majority_share", "loss")


class Champion:
    """A champion's re-simulated trajectory (champions/NAME.csv) as columns."""

    def __init__(self, path, columns):
        self.path = path
        self.columns = columns  # name -> list of floats, CHAMPION_COLUMNS


class Run:
    """A run directory, read and checked. Attributes:
    path, label (set by the caller), name, trajectory, robots, kappa, chance,
    metric_start_s (when metrics and windows start: climb + random velocity +
    settling), generations (list of Generation, index = generation),
    flights (task_id -> Flight, initial and evolved flights), pretrain (dict
    or None), summary (dict or None), champions (name -> Champion, those
    present, when loaded), finished (summary.json exists), notes (strings)."""

    def __init__(self, path, load_champions=True):
        self.path = path.rstrip("/") or path
        self.label = os.path.basename(os.path.abspath(self.path))
        self.notes = []
        if not os.path.isdir(self.path):
            raise RunError("%s: no such run directory" % self.path)
        self._experiment()
        summary_path = self._file("summary.json")
        self.finished = os.path.exists(summary_path)
        self.summary = self._summary(summary_path) if self.finished else None
        in_progress = not self.finished
        # generations.jsonl first: flights land before the generation that
        # lists them, so flights.jsonl is at least as complete.
        self._generations(in_progress)
        self._flights(in_progress)
        self._check_references()
        self.pretrain = self._pretrain()
        self.champions = self._champions() if load_champions else {}

    def _file(self, name):
        return os.path.join(self.path, name)

    # --- experiment.json

    def _experiment(self):
        path = self._file("experiment.json")
        e = _read_json(path)
        w = _Where(path)
        self.experiment = e
        self.name = w.get(e, "name", "str")
        flight = w.get(e, "flight", "dict")
        self.trajectory = w.get(flight, "trajectory", "str", "flight")
        self.robots = w.get(flight, "robots", "int", "flight")
        if self.robots < 1:
            w.fail("'flight.robots' should be at least 1")
        self.metric_start_s = sum(float(w.get(flight, k, "num", "flight"))
                                  for k in ("climb_s", "random_velocity_s", "settle_s"))
        objective = w.get(e, "objective", "dict")
        self.kappa = float(w.get(objective, "kappa", "num", "objective"))
        ga = w.get(e, "ga", "dict")
        self.generations_planned = w.get(ga, "generations", "int", "ga")
        self.chance = 1.0 / self.robots

    # --- generations.jsonl

    def _generations(self, in_progress):
        path = self._file("generations.jsonl")
        self.generations = []
        for n, rec in _read_jsonl(path, in_progress, self.notes):
            w = _Where(path, n)
            g = Generation()
            g.generation = w.get(rec, "generation", "int")
            if g.generation != len(self.generations):
                w.fail("damaged (generation %d where %d was expected)" % (g.generation, len(self.generations)))
            g.population = []
            for k, ind in enumerate(w.get(rec, "population", "list")):
                ctx = "population[%d]" % k
                g.population.append((w.get(ind, "task_id", "int", ctx), _num(w.get(ind, "F", "num?", ctx)),
                                     _num(w.get(ind, "P", "num?", ctx)), _num(w.get(ind, "Y", "num?", ctx))))
            g.offspring = []
            for k, ind in enumerate(w.get(rec, "offspring", "list")):
                ctx = "offspring[%d]" % k
                g.offspring.append((w.get(ind, "task_id", "int", ctx), w.get(ind, "ok", "bool", ctx),
                                    _num(w.get(ind, "F", "num?", ctx)), _num(w.get(ind, "P", "num?", ctx)),
                                    _num(w.get(ind, "Y", "num?", ctx))))
            d = w.get(rec, "discriminator", "dict")
            g.loss = _num(w.get(d, "loss", "num?", "discriminator"))
            g.train_accuracy = _num(w.get(d, "accuracy", "num?", "discriminator"))
            # Runs older than the held-out tally lack these keys.
            g.held_out_accuracy = _num(w.get(d, "held_out_accuracy", "num?", "discriminator", optional=True))
            hw = w.get(d, "held_out_windows", "int", "discriminator", optional=True)
            g.held_out_windows = 0 if hw is None else hw
            chance = w.get(d, "chance", "num?", "discriminator", optional=True)
            g.chance = self.chance if chance is None else float(chance)
            g.majority_share = _num(w.get(d, "majority_share", "num?", "discriminator", optional=True))
            self.generations.append(g)

    # --- flights.jsonl

    def _flights(self, in_progress):
        path = self._file("flights.jsonl")
        self.flights = {}
        self.pretrain_flights = 0
        for n, rec in _read_jsonl(path, in_progress, self.notes):
            w = _Where(path, n)
            phase = w.get(rec, "phase", "str")
            if phase not in PHASES:
                w.fail("damaged ('phase' is %s)" % json.dumps(phase)[:40])
            task_id = w.get(rec, "task_id", "int")
            if phase == "pretrain":
                self.pretrain_flights += 1
                continue
            f = _flight(w, rec, phase, task_id)
            if task_id in self.flights:
                w.fail("damaged (task %d recorded twice)" % task_id)
            self.flights[task_id] = f

    def _check_references(self):
        gpath = self._file("generations.jsonl")
        for g in self.generations:
            for task_id in [p[0] for p in g.population] + [o[0] for o in g.offspring]:
                if task_id not in self.flights:
                    raise RunError("%s: damaged (no flight with task_id %d, which generation %d of %s lists)"
                                   % (self._file("flights.jsonl"), task_id, g.generation, gpath))

    def flights_of(self, generation):
        """The flights flown in `generation` (its offspring; generation 0: the
        initial population), in task order."""
        return [f for f in sorted(self.flights.values(), key=lambda f: f.task_id) if f.generation == generation]

    # --- pretrain.json, summary.json, champions

    def _pretrain(self):
        path = self._file("pretrain.json")
        if not os.path.exists(path):
            self.notes.append("%s: not there yet (pretraining)" % path)
            return None
        p = _read_json(path)
        w = _Where(path)
        history = w.get(p, "history", "list", optional=True) or []
        rows = []
        for k, h in enumerate(history):
            ctx = "history[%d]" % k
            rows.append((w.get(h, "epoch", "int", ctx), _num(w.get(h, "loss", "num?", ctx)),
                         _num(w.get(h, "train_accuracy", "num?", ctx)), _num(w.get(h, "test_accuracy", "num?", ctx))))
        chance = w.get(p, "chance", "num?", optional=True)
        return {"history": rows, "chance": self.chance if chance is None else float(chance),
                "flights": w.get(p, "flights", "int", optional=True) or 0,
                "crashed_left_out": w.get(p, "crashed_flights_left_out", "int", optional=True) or 0,
                "test_flights": w.get(p, "test_flights", "int", optional=True) or 0,
                "weights": w.get(p, "weights", "str", optional=True)}

    def _summary(self, path):
        s = _read_json(path)
        w = _Where(path)
        out = {}
        for name in CHAMPIONS:
            c = w.get(s, "champion_" + name, "dict", optional=True)
            if c is not None:
                out[name] = {"F": _num(w.get(c, "F", "num?", "champion_" + name)),
                             "P": _num(w.get(c, "P", "num?", "champion_" + name)),
                             "Y": _num(w.get(c, "Y", "num?", "champion_" + name)),
                             "task_id": w.get(c, "task_id", "int", "champion_" + name),
                             "generation": w.get(c, "generation", "int", "champion_" + name)}
        return out

    def _champions(self):
        out = {}
        for name in CHAMPIONS:
            path = self._file(os.path.join("champions", name + ".csv"))
            if not os.path.exists(path):
                continue
            text = _read_bytes(path)
            try:
                lines = text.decode("ascii").split("\n")
            except UnicodeDecodeError:
                raise RunError("%s: damaged (not a text file)" % path) from None
            if lines and lines[-1] == "":
                lines.pop()
            if not lines or tuple(lines[0].strip().split(",")) != CHAMPION_COLUMNS:
                raise RunError("%s line 1: damaged (the header should be %s)" % (path, ",".join(CHAMPION_COLUMNS)))
            cols = [[] for _ in CHAMPION_COLUMNS]
            for n, line in enumerate(lines[1:], 2):
                parts = line.split(",")
                if len(parts) != len(CHAMPION_COLUMNS):
                    raise RunError("%s line %d: damaged (%d fields, %d expected)"
                                   % (path, n, len(parts), len(CHAMPION_COLUMNS)))
                try:
                    vals = [float(x) for x in parts]
                except ValueError:
                    raise RunError("%s line %d: damaged (a field is not a number)" % (path, n)) from None
                for c, v in zip(cols, vals):
                    c.append(v)
            if not cols[0]:
                raise RunError("%s: damaged (no samples)" % path)
            out[name] = Champion(path, dict(zip(CHAMPION_COLUMNS, cols)))
        return out
