#!/usr/bin/python3
"""flock-plot against a real (tiny) run: every figure is drawn as a valid PNG
and SVG, each figure's CSV holds the run directory's numbers (recomputed here
from the JSONL and CSV files, not through tools/plot), damaged and missing
files exit 2 naming the file, figures a run cannot support are skipped with a
line each, runs are pooled and put in rows, and --follow ends when
summary.json appears.

Usage: test_flock_plot.py FLOCK_COORDINATOR EXPERIMENT.json [--run DIR]
(--run reuses a finished run directory instead of making one). The
coordinator publishes progress over DDS: run it inside tests/netns-run.sh
(ctest is, under `make test`).
"""

import csv
import json
import math
import os
import re
import shutil
import struct
import subprocess
import sys
import tempfile
import time
import unittest

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
PLOT = os.path.join(SOURCE, "tools", "flock-plot")
FAILED = 1e9
ARGS = {}


def plot(*args, timeout=120):
    return subprocess.run(["/usr/bin/python3", PLOT, *args], capture_output=True, text=True, timeout=timeout)


def jsonl(path):
    with open(path) as f:
        return [json.loads(line) for line in f if line.strip()]


def read_text(path):
    with open(path) as f:
        return f.read()


def write_text(path, text):
    with open(path, "w") as f:
        f.write(text)


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    return math.nan if s in ("", None) else float(s)


def worst(v):
    return FAILED if v is None else float(v)


def close(a, b):
    if isinstance(a, float) and math.isnan(a):
        return isinstance(b, float) and math.isnan(b)
    return math.isclose(a, b, rel_tol=1e-12, abs_tol=1e-12)


def png_size(path):
    """(width, height) of a PNG; raises if the file is not one."""
    with open(path, "rb") as f:
        head = f.read(24)
    if head[:8] != b"\x89PNG\r\n\x1a\n" or head[12:16] != b"IHDR":
        raise AssertionError("%s is not a PNG" % path)
    return struct.unpack(">II", head[16:24])


class Fixture:
    """One finished tiny run and its figures, made once for every test."""
    run = None
    out = None
    tmp = None
    stdout = ""


def setUpModule():
    Fixture.tmp = tempfile.mkdtemp(prefix="privflock-plot.")
    if ARGS.get("run"):
        Fixture.run = ARGS["run"]
    else:
        Fixture.run = os.path.join(Fixture.tmp, "tiny")
        r = subprocess.run([ARGS["coordinator"], ARGS["experiment"], "--out", Fixture.run, "--local-threads", "2"],
                           capture_output=True, text=True, timeout=300)
        if r.returncode != 0:
            raise RuntimeError("the tiny run failed: " + r.stderr[-2000:])
    Fixture.out = os.path.join(Fixture.tmp, "figures")
    r = plot(Fixture.run, "--out", Fixture.out, "--dpi", "150")
    if r.returncode != 0:
        raise RuntimeError("flock-plot failed (%d): %s" % (r.returncode, r.stderr))
    Fixture.stdout = r.stdout + r.stderr


def tearDownModule():
    shutil.rmtree(Fixture.tmp, ignore_errors=True)


def run_file(name):
    return os.path.join(Fixture.run, name)


def out_csv(name):
    return read_csv(os.path.join(Fixture.out, name + ".csv"))


# Drawn from flock-eval's reports (--eval), not from run directories:
# tests/tools/test_flock_report.py covers them.
EVAL_FIGURES = ("generalisation", "noise")


def figure_names():
    """The figures drawn from run directories (--list, less EVAL_FIGURES)."""
    r = plot("--list")
    assert r.returncode == 0, r.stderr
    return [line.split()[0] for line in r.stdout.splitlines() if line.strip() and line.split()[0] not in EVAL_FIGURES]


def copy_run(name):
    dst = os.path.join(Fixture.tmp, name)
    shutil.rmtree(dst, ignore_errors=True)
    shutil.copytree(Fixture.run, dst, ignore=shutil.ignore_patterns("figures", "checkpoint", "workers"))
    return dst


class Files(unittest.TestCase):
    # Every figure is drawn, as a PNG of a sensible size, an SVG and a CSV.
    def test_every_figure_is_drawn(self):
        names = figure_names()
        self.assertGreaterEqual(len(names), 10)
        for name in names:
            with self.subTest(figure=name):
                png = os.path.join(Fixture.out, name + ".png")
                w, h = png_size(png)
                self.assertTrue(500 <= w <= 4000 and 300 <= h <= 5000, (w, h))
                self.assertGreater(os.path.getsize(png), 20000)
                with open(os.path.join(Fixture.out, name + ".svg"), "rb") as f:
                    self.assertIn(b"<svg", f.read(2000))
                self.assertGreater(len(out_csv(name)), 0)
        self.assertNotIn("skipping", Fixture.stdout)

    # The gene schema the plots use is the C++ one (common/chromosome.cpp).
    def test_gene_schema_matches_cpp(self):
        sys.path.insert(0, os.path.join(SOURCE, "tools"))
        from plot.schema import GENES
        with open(os.path.join(SOURCE, "common", "chromosome.cpp")) as f:
            text = f.read()
        body = text[text.index("kGeneSchema{{"):text.index("}};")]
        cpp = [(n, float(lo), float(hi)) for n, lo, hi in re.findall(r'\{"(\w+)", ([-\d.]+), ([-\d.]+)\}', body)]
        self.assertEqual(cpp, list(GENES))


class Numbers(unittest.TestCase):
    """Each CSV against the run directory's own records."""

    @classmethod
    def setUpClass(cls):
        cls.gens = jsonl(run_file("generations.jsonl"))
        cls.flights = {f["task_id"]: f for f in jsonl(run_file("flights.jsonl")) if f["phase"] != "pretrain"}

    def _box_rows(self, name):
        rows = {(int(r["generation"]), r["group"]): r for r in out_csv(name)}
        self.assertEqual(len(rows), 2 * len(self.gens))
        return rows

    def _check_box(self, row, values):
        a = np.asarray(values, dtype=float)
        self.assertEqual(int(row["n"]), a.size)
        for field, q in (("q1", 25), ("median", 50), ("q3", 75)):
            self.assertTrue(close(num(row[field]), float(np.percentile(a, q))), (field, row))
        self.assertTrue(close(num(row["min"]), float(a.min())) and close(num(row["max"]), float(a.max())))

    # Figs. 3 and 4: the population's and the new chromosomes' F and Υ per generation.
    def test_fitness_and_genetic(self):
        for name, key in (("fitness", "F"), ("genetic", "Y")):
            rows = self._box_rows(name)
            for g in self.gens:
                n = g["generation"]
                self._check_box(rows[(n, "population")], [worst(p[key]) for p in g["population"]])
                self._check_box(rows[(n, "new")], [worst(o[key]) for o in g["offspring"]])

    # Fig. 5: P of the population, the discriminator's accuracies.
    def test_privacy(self):
        rows = {int(r["generation"]): r for r in out_csv("privacy")}
        for g in self.gens:
            self._check_box(rows[g["generation"]], [p["P"] for p in g["population"] if p["P"] is not None])
        acc = {int(r["generation"]): r for r in out_csv("privacy-accuracy")}
        self.assertEqual(len(acc), len(self.gens))
        for g in self.gens:
            d, row = g["discriminator"], acc[g["generation"]]
            self.assertTrue(close(num(row["train_accuracy"]), d["accuracy"]))
            self.assertTrue(close(num(row["held_out_accuracy"]), d["held_out_accuracy"]))

    # Fig. 6: every ok flight up to the generation, online and pretrained P.
    def test_tradeoff(self):
        rows = out_csv("tradeoff")
        snaps = sorted({int(r["up_to_generation"]) for r in rows})
        self.assertEqual(snaps, [s for s in (5, 10, 20, 50) if s < len(self.gens)])
        self.assertTrue(any(r["P_pretrained"] != "" for r in rows))
        for snap in snaps:
            got = {int(r["task_id"]): (num(r["F"]), num(r["P"]), num(r["P_pretrained"]))
                   for r in rows if int(r["up_to_generation"]) == snap}
            want = {t: (f["F"], f["P"], math.nan if f.get("P_pretrained") is None else f["P_pretrained"])
                    for t, f in self.flights.items() if f["generation"] <= snap and f["status"] == "ok"
                    and f["F"] is not None and f["P"] is not None}
            self.assertEqual(set(got), set(want))
            for t in want:
                self.assertTrue(all(close(a, b) for a, b in zip(got[t], want[t])), t)

    # Fig. 7: the drawn samples are the champion CSVs' positions, for every robot.
    def test_champions(self):
        rows = out_csv("champions")
        for name in ("min_F", "min_Y"):
            src = {(float(r["t"]), int(r["robot"])): r for r in read_csv(run_file("champions/%s.csv" % name))}
            drawn = [r for r in rows if r["champion"] == name]
            self.assertGreater(len(drawn), 0)
            self.assertEqual({int(r["robot"]) for r in drawn}, {k[1] for k in src})
            for r in drawn:
                s = src[(float(r["t"]), int(r["robot"]))]
                self.assertTrue(all(close(num(r[k]), float(s[k])) for k in ("x", "y", "z")))
                self.assertEqual(int(r["is_leader"]), int(float(s["is_leader"])))

    # Fig. 8: medians of the statistics per generation, histogram totals.
    def test_metrics(self):
        rows = {(int(r["generation"]), r["quantity"]): r for r in out_csv("metrics")}
        for g in range(len(self.gens)):
            ok = [f for f in self.flights.values() if f["generation"] == g and f["status"] == "ok"]
            for q, get in (("alignment", lambda f: f["metrics"]["alignment_mean"]),
                           ("speed_mps", lambda f: f["extras"]["speed_mean_mps"]),
                           ("spacing_m", lambda f: f["extras"]["spacing_mean_m"]),
                           ("tracking_error_m", lambda f: f["metrics"]["tracking_error_mean_m"])):
                v = [get(f) for f in ok if get(f) is not None]
                self.assertEqual(int(rows[(g, q)]["n"]), len(v))
                self.assertTrue(close(num(rows[(g, q)]["median"]), float(np.median(v))), (g, q))
            crashed = sum(1 for f in ok if f["extras"]["crashed_robots"] > 0)
            self.assertTrue(close(num(rows[(g, "crash_rate")]["median"]), crashed / len(ok)))
        evolved = [f for f in self.flights.values() if f["phase"] == "evolve" and f["status"] == "ok"]
        for q in ("alignment", "speed_mps"):
            counts = [int(r["count"]) for r in out_csv("metrics-distributions") if r["quantity"] == q]
            self.assertEqual(sum(counts), len(evolved), q)

    # SM1: gene histograms and medians of the population, via its flights' genes.
    def test_genes(self):
        meds = {(int(r["generation"]), r["gene"]): r for r in out_csv("genes-median")}
        counts = {}
        for r in out_csv("genes"):
            key = (int(r["generation"]), r["gene"])
            counts[key] = counts.get(key, 0) + int(r["count"])
        names = [r["gene"] for r in out_csv("genes-median") if r["generation"] == "0"]
        self.assertEqual(len(names), 16)
        for g in self.gens:
            genes = np.asarray([self.flights[p["task_id"]]["genes"] for p in g["population"]])
            for i, name in enumerate(names):
                key = (g["generation"], name)
                self.assertEqual(counts[key], len(g["population"]))
                self.assertTrue(close(num(meds[key]["median"]), float(np.median(genes[:, i]))))

    # SM4: every flying robot's sample after the settling cut-off is counted, by role.
    def test_velocity(self):
        e = json.loads(read_text(run_file("experiment.json")))["flight"]
        start = e["climb_s"] + e["random_velocity_s"] + e["settle_s"]
        rows = out_csv("velocity")
        for name in {r["champion"] for r in rows}:
            src = [r for r in read_csv(run_file("champions/%s.csv" % name))
                   if float(r["t"]) >= start - 1e-9 and float(r["crashed"]) == 0]
            for role, lead in (("leader", 1), ("followers", 0)):
                speeds = [math.sqrt(sum(float(r[k]) ** 2 for k in ("vx", "vy", "vz"))) for r in src
                          if int(float(r["is_leader"])) == lead]
                got = [r for r in rows if r["champion"] == name and r["quantity"] == "speed" and r["role"] == role]
                self.assertEqual(sum(int(r["count"]) for r in got), len(speeds))
                self.assertTrue(math.isclose(num(got[0]["mean"]), float(np.mean(speeds)), rel_tol=1e-9))

    # Pretraining curves: pretrain.json's history.
    def test_pretrain(self):
        hist = json.loads(read_text(run_file("pretrain.json")))["history"]
        rows = out_csv("pretrain")
        self.assertEqual(len(rows), len(hist))
        for h, r in zip(hist, rows):
            self.assertEqual(int(r["epoch"]), h["epoch"])
            self.assertTrue(close(num(r["loss"]), h["loss"]) and close(num(r["held_out_accuracy"]), h["test_accuracy"]))


class Errors(unittest.TestCase):
    # A damaged generations.jsonl (a line that is not JSON) exits 2 naming the file and line.
    def test_damaged_generations(self):
        run = copy_run("damaged")
        path = os.path.join(run, "generations.jsonl")
        lines = read_text(path).splitlines(True)
        lines[2] = lines[2][: len(lines[2]) // 2] + "\n"
        write_text(path, "".join(lines))
        r = plot(run, "--out", os.path.join(run, "figures"))
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(path + " line 3", r.stderr)
        self.assertFalse(os.path.exists(os.path.join(run, "figures", "fitness.png")))

    # A missing flights.jsonl, a record lacking a key, a missing run: exit 2 naming the file.
    def test_missing_and_incomplete(self):
        run = copy_run("missing")
        os.unlink(os.path.join(run, "flights.jsonl"))
        r = plot(run, "--out", os.path.join(run, "figures"))
        self.assertEqual(r.returncode, 2)
        self.assertIn(os.path.join(run, "flights.jsonl") + ": missing", r.stderr)
        run = copy_run("incomplete")
        path = os.path.join(run, "generations.jsonl")
        recs = jsonl(path)
        del recs[1]["population"]
        write_text(path, "".join(json.dumps(x) + "\n" for x in recs))
        r = plot(run, "--out", os.path.join(run, "figures"))
        self.assertEqual(r.returncode, 2)
        self.assertIn(path + " line 2: missing key 'population'", r.stderr)
        r = plot(os.path.join(Fixture.tmp, "no-such-run"), "--out", Fixture.tmp)
        self.assertEqual(r.returncode, 2)
        self.assertIn("no-such-run", r.stderr)

    # Bad command lines exit 2; --help names every flag.
    def test_command_line(self):
        self.assertEqual(plot().returncode, 2)
        self.assertEqual(plot(Fixture.run, "--figure", "nonsense").returncode, 2)
        self.assertEqual(plot(Fixture.run, copy_run("second")).returncode, 2)  # two runs need --out
        h = plot("--help")
        self.assertEqual(h.returncode, 0)
        for flag in ("--out", "--figure", "--list", "--follow", "--interval", "--dpi"):
            self.assertIn(flag, h.stdout)


class Partial(unittest.TestCase):
    # A run still in generation 0 (no summary, no champions, a line being
    # written): the figures it cannot support are skipped, one line each.
    def test_in_progress_skips(self):
        run = copy_run("young")
        for name in ("summary.json",):
            os.unlink(os.path.join(run, name))
        shutil.rmtree(os.path.join(run, "champions"))
        path = os.path.join(run, "generations.jsonl")
        lines = read_text(path).splitlines(True)
        write_text(path, lines[0] + lines[1][:40])
        some = [a for n in ("fitness", "tradeoff", "champions", "metrics-distributions", "velocity")
                for a in ("--figure", n)]
        r = plot(run, "--out", os.path.join(run, "figures"), "--dpi", "60", *some)
        self.assertEqual(r.returncode, 0, r.stderr)
        skipped = sorted(re.findall(r"skipping ([\w-]+):", r.stderr))
        self.assertEqual(skipped, ["champions", "metrics-distributions", "tradeoff", "velocity"])
        self.assertEqual(len([ln for ln in r.stderr.splitlines() if "skipping" in ln]), 4)
        self.assertIn("still being written", r.stderr)
        self.assertTrue(os.path.exists(os.path.join(run, "figures", "fitness.png")))

    # Runs of one experiment are pooled into one panel; another trajectory class is another row, in the paper's order.
    def test_overlay_and_rows(self):
        a, b, c = copy_run("seed-a"), copy_run("seed-b"), copy_run("line-run")
        path = os.path.join(c, "experiment.json")
        e = json.loads(read_text(path))
        e["flight"]["trajectory"] = "line"
        write_text(path, json.dumps(e))
        out = os.path.join(Fixture.tmp, "overlay")
        r = plot(a, b, c, "--out", out, "--figure", "fitness", "--dpi", "60")
        self.assertEqual(r.returncode, 0, r.stderr)
        rows = read_csv(os.path.join(out, "fitness.csv"))
        panels = list(dict.fromkeys(r["panel"] for r in rows))
        self.assertEqual([p.split()[0] for p in panels], ["line", "sine"])
        sine = [r for r in rows if r["panel"] == panels[1]]
        self.assertEqual({r["run"] for r in sine}, {"pooled", "seed-a", "seed-b"})
        pooled = [r for r in sine if r["run"] == "pooled" and r["group"] == "population"]
        single = [r for r in rows if r["panel"] == panels[0] and r["group"] == "population"]
        self.assertEqual([int(r["n"]) for r in pooled], [2 * int(r["n"]) for r in single])

    # --follow redraws as generations land and ends once summary.json appears.
    def test_follow(self):
        run = copy_run("followed")
        summary = read_text(os.path.join(run, "summary.json"))
        os.unlink(os.path.join(run, "summary.json"))
        path = os.path.join(run, "generations.jsonl")
        lines = read_text(path).splitlines(True)
        write_text(path, "".join(lines[:2]))
        out = os.path.join(run, "figures")
        p = subprocess.Popen(["/usr/bin/python3", PLOT, "--follow", run, "--figure", "fitness", "--interval", "0.2",
                              "--dpi", "60"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        try:
            csv_path = os.path.join(out, "fitness.csv")
            deadline = time.time() + 60
            while not os.path.exists(csv_path) and time.time() < deadline:
                time.sleep(0.1)
            self.assertEqual(len({r["generation"] for r in read_csv(csv_path)}), 2)
            write_text(path, "".join(lines))
            write_text(os.path.join(run, "summary.json"), summary)
            stdout, stderr = p.communicate(timeout=60)
        finally:
            if p.poll() is None:
                p.kill()
        self.assertEqual(p.returncode, 0, stderr)
        self.assertIn("(finished)", stdout)
        self.assertEqual(len({r["generation"] for r in read_csv(csv_path)}), len(lines))


if __name__ == "__main__":
    argv = sys.argv[1:]
    if "--run" in argv:
        i = argv.index("--run")
        ARGS["run"] = argv[i + 1]
        del argv[i:i + 2]
    if len(argv) < 2 and "run" not in ARGS:
        sys.exit(__doc__)
    if len(argv) >= 2:
        ARGS["coordinator"], ARGS["experiment"] = argv[:2]
        argv = argv[2:]
    unittest.main(argv=[sys.argv[0]] + argv, verbosity=2)
