#!/usr/bin/python3
"""flock-report (make reproduce's REPORT.md) and flock-plot's flock-eval
figures on a tiny reproduction folder made here: one tiny run
(flock-coordinator) copied as the line, sine and chevron runs with their
experiment's trajectory set, and real flock-eval reports on them (2 flights
per controller, 1 retraining epoch). REPORT.md is written and regenerated
byte for byte, every claim row's verdict is its rule's on the evidence, a
missing or damaged input exits 2 naming the file, and the SM2 and SM3
figures are valid PNGs whose CSVs equal the flock-eval JSON.

Usage: test_flock_report.py FLOCK_COORDINATOR FLOCK_EVAL EXPERIMENT.json
The coordinator publishes progress over DDS: run it inside
tests/netns-run.sh (ctest is, under `make test`).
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
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, os.path.join(SOURCE, "tools"))

from reproduce import claims as claims_mod  # noqa: E402
from reproduce import rules  # noqa: E402
from reproduce.inputs import Inputs  # noqa: E402

REPORT = os.path.join(SOURCE, "tools", "flock-report")
PLOT = os.path.join(SOURCE, "tools", "flock-plot")
TRAJECTORIES = ("line", "sine", "chevron")
ARGS = {}


class Fixture:
    tmp = folder = None


def sh(*cmd, timeout=120):
    r = subprocess.run(list(cmd), capture_output=True, text=True, timeout=timeout)
    if r.returncode != 0:
        raise RuntimeError("%s failed (%d): %s" % (os.path.basename(cmd[0]), r.returncode, r.stderr[-2000:]))
    return r


def _runs(folder):
    tiny = os.path.join(Fixture.tmp, "tiny")
    sh(ARGS["coordinator"], ARGS["experiment"], "--out", tiny, "--local-threads", "2", timeout=300)
    for t in TRAJECTORIES:
        dst = os.path.join(folder, "runs", t)
        shutil.copytree(tiny, dst)
        path = os.path.join(dst, "experiment.json")
        with open(path) as f:
            e = json.load(f)
        e["flight"]["trajectory"] = t
        e["name"] = "tiny-" + t
        with open(path, "w") as f:
            json.dump(e, f, indent=2)


def _evals(folder):
    ev = ARGS["eval"]
    common = ["--flights", "2", "--noise", "0,0.25,1,4", "--threads", "2"]
    for t in TRAJECTORIES:
        for order in ("index", "shuffled"):
            sh(ev, "champions", os.path.join(folder, "runs", t), "--order", order, "--epochs", "1", *common,
               "--out", os.path.join(folder, "eval", "champions-%s-%s.json" % (t, order)))
    for order in ("index", "shuffled"):
        sh(ev, "matrix", *[os.path.join(folder, "runs", t) for t in TRAJECTORIES], "--order", order, *common,
           "--out", os.path.join(folder, "eval", "matrix-%s.json" % order))


def setUpModule():
    Fixture.tmp = tempfile.mkdtemp(prefix="privflock-report.")
    Fixture.folder = os.path.join(Fixture.tmp, "reproduce")
    for sub in ("runs", "eval", "meta", "figures"):
        os.makedirs(os.path.join(Fixture.folder, sub))
    _runs(Fixture.folder)
    _evals(Fixture.folder)
    with open(os.path.join(Fixture.folder, "meta", "commit.txt"), "w") as f:
        f.write("test-commit (0000)\n")
    with open(os.path.join(Fixture.folder, "meta", "command.txt"), "w") as f:
        f.write("make reproduce\n")
    evals = [a for p in sorted(os.listdir(os.path.join(Fixture.folder, "eval")))
             for a in ("--eval", os.path.join(Fixture.folder, "eval", p))]
    sh("/usr/bin/python3", PLOT, *evals, "--out", os.path.join(Fixture.folder, "figures"), "--dpi", "80")
    sh("/usr/bin/python3", REPORT, Fixture.folder)


def tearDownModule():
    shutil.rmtree(Fixture.tmp, ignore_errors=True)


def report_path():
    return os.path.join(Fixture.folder, "REPORT.md")


def read(path, mode="r"):
    with open(path, mode) as f:
        return f.read()


def claim_rows(text):
    """{claim number: (paper, ours, verdict)} from the report's table."""
    rows = {}
    for line in text.splitlines():
        m = re.match(r"^\| (\d) \| (.*) \| (.*) \| (.*) \| \*\*(.*)\*\* \|$", line)
        if m:
            rows[int(m.group(1))] = (m.group(3), m.group(4), m.group(5))
    return rows


def report_cli(*args):
    return subprocess.run(["/usr/bin/python3", REPORT, *args], capture_output=True, text=True, timeout=60)


class Report(unittest.TestCase):
    def test_every_claim_has_a_row_and_a_verdict(self):
        rows = claim_rows(read(report_path()))
        self.assertEqual(sorted(rows), list(range(1, 8)))
        for k, (_paper, ours, verdict) in rows.items():
            self.assertIn(verdict, (rules.HOLDS, rules.PARTLY, rules.FAILS), k)
            self.assertTrue(ours.strip(), k)

    def test_regenerated_identically(self):
        first = read(report_path(), "rb")
        out = os.path.join(Fixture.tmp, "again.md")
        r = report_cli(Fixture.folder, "--out", out)
        self.assertEqual(r.returncode, 0, r.stderr)
        self.assertEqual(read(out, "rb"), first)

    def test_header_names_commit_command_and_runs(self):
        text = read(report_path())
        self.assertIn("`test-commit (0000)`", text)
        self.assertIn("`make reproduce`", text)
        for t in TRAJECTORIES:
            self.assertIn("| runs/%s | tiny-%s |" % (t, t), text)
        self.assertNotIn(Fixture.tmp, text)  # paths relative to the folder

    def test_verdicts_are_the_rules(self):
        rows = claim_rows(read(report_path()))
        for c in claims_mod.evaluate(Inputs(Fixture.folder)):
            self.assertEqual(rows[c.number][2], c.verdict, c.number)

    def test_pretrain_row_from_pretrain_json(self):
        # Claim 1 recomputed from the files, not through tools/reproduce.
        accs = [json.loads(read(os.path.join(Fixture.folder, "runs", t, "pretrain.json")))["test_accuracy"]
                for t in TRAJECTORIES]
        ok = all(a >= 0.869 - 0.05 for a in accs)
        none = all(a < 0.869 - 0.15 for a in accs)
        want = rules.HOLDS if ok else rules.FAILS if none else rules.PARTLY
        paper, ours, verdict = claim_rows(read(report_path()))[1]
        self.assertEqual(verdict, want)
        self.assertIn("86.9 %", paper)
        self.assertIn("%.1f %%" % (100 * accs[0]), ours)

    def test_generalisation_row_from_matrix_json(self):
        m = json.loads(read(os.path.join(Fixture.folder, "eval", "matrix-index.json")))
        names = [d["name"] for d in m["discriminators"]]
        sets = [f["name"] for f in m["flight_sets"]]
        t0 = next(t for t in m["tables"] if t["noise_variance"] == 0)

        def acc(d, f):
            return t0["cells"][names.index(d)][sets.index(f)]["accuracy"]
        want = rules.rule_generalise(acc("D_line", "chevron"), acc("D_chevron", "chevron"),
                                     acc("D_chevron", "line"), acc("D_line", "line"), m["chance"])
        self.assertEqual(claim_rows(read(report_path()))[6][2], want)


class BadInput(unittest.TestCase):
    def copy(self):
        dst = tempfile.mkdtemp(dir=Fixture.tmp)
        folder = os.path.join(dst, "reproduce")
        shutil.copytree(Fixture.folder, folder)
        return folder

    def expect_2(self, folder, name):
        r = report_cli(folder)
        self.assertEqual(r.returncode, 2, r.stderr)
        self.assertIn(name, r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1, r.stderr)

    def test_missing_eval_report(self):
        folder = self.copy()
        os.unlink(os.path.join(folder, "eval", "matrix-shuffled.json"))
        self.expect_2(folder, os.path.join(folder, "eval", "matrix-shuffled.json") + ": missing")

    def test_missing_run_file(self):
        folder = self.copy()
        os.unlink(os.path.join(folder, "runs", "sine", "summary.json"))
        self.expect_2(folder, os.path.join(folder, "runs", "sine", "summary.json") + ": missing")

    def test_missing_meta(self):
        folder = self.copy()
        os.unlink(os.path.join(folder, "meta", "commit.txt"))
        self.expect_2(folder, "commit.txt: missing")

    def test_damaged_eval_report(self):
        folder = self.copy()
        path = os.path.join(folder, "eval", "champions-line-index.json")
        with open(path, "w") as f:
            f.write('{"command": "champions"')
        self.expect_2(folder, path + ": damaged")

    def test_wrong_kind_of_report(self):
        folder = self.copy()
        shutil.copy(os.path.join(folder, "eval", "matrix-index.json"),
                    os.path.join(folder, "eval", "champions-sine-index.json"))
        self.expect_2(folder, "champions-sine-index.json")

    def test_no_folder(self):
        self.expect_2(os.path.join(Fixture.tmp, "none"), "no such folder")


def png_ok(path):
    with open(path, "rb") as f:
        head = f.read(24)
    return head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR" and min(struct.unpack(">II", head[16:24])) > 0


def csv_rows(name):
    with open(os.path.join(Fixture.folder, "figures", name + ".csv"), newline="") as f:
        return list(csv.DictReader(f))


def num(s):
    return math.nan if s == "" else float(s)


def same(a, b):
    if a is None:
        return b == ""
    return math.isclose(float(a), num(b), rel_tol=0, abs_tol=0) or (math.isnan(float(a)) and b == "")


VERDICT_KEYS = ("accuracy", "correct", "windows", "flights", "chance", "mean_P")


def check_verdict(test, v, row, where):
    if v is None:
        test.assertEqual(row["accuracy"], "", where)
        return
    for k in VERDICT_KEYS:
        test.assertTrue(same(v[k], row[k]), "%s %s: %s vs %s" % (where, k, v[k], row[k]))
    test.assertTrue(same(v["wilson95"][0], row["wilson_lo"]) and same(v["wilson95"][1], row["wilson_hi"]), where)


class EvalFigures(unittest.TestCase):
    def test_pngs(self):
        for name in ("generalisation", "noise"):
            self.assertTrue(png_ok(os.path.join(Fixture.folder, "figures", name + ".png")), name)
            self.assertTrue(os.path.getsize(os.path.join(Fixture.folder, "figures", name + ".svg")) > 0)

    def test_generalisation_csv_is_the_matrix_json(self):
        rows = csv_rows("generalisation")
        want = []
        for order in ("index", "shuffled"):
            m = json.loads(read(os.path.join(Fixture.folder, "eval", "matrix-%s.json" % order)))
            for t in m["tables"]:
                for i, d in enumerate(m["discriminators"]):
                    for j, f in enumerate(m["flight_sets"]):
                        want.append((order, t["noise_variance"], d["name"], f["name"], t["cells"][i][j]))
        self.assertEqual(len(rows), len(want))
        for row, (order, s2, d, f, v) in zip(rows, want):
            where = "%s σ²=%g %s on %s" % (order, s2, d, f)
            self.assertEqual((row["order"], float(row["noise_variance"]), row["discriminator"], row["flight_set"]),
                             (order, s2, d, f))
            check_verdict(self, v, row, where)

    def test_noise_csv_is_the_champions_json(self):
        rows = {(r["run"], r["order"], r["controller"], float(r["noise_variance"]), r["adversary"]): r
                for r in csv_rows("noise")}
        n = 0
        for t in TRAJECTORIES:
            for order in ("index", "shuffled"):
                c = json.loads(read(os.path.join(Fixture.folder, "eval", "champions-%s-%s.json" % (t, order))))
                for ctl in c["controllers"]:
                    for o in ctl["observations"]:
                        for a in ("final", "pretrained", "retrained"):
                            row = rows[(c["run"], order, ctl["role"], o["noise_variance"], a)]
                            check_verdict(self, o[a], row, "%s %s %s %s" % (t, order, ctl["role"], a))
                            if a == "retrained" and o[a] is not None:
                                self.assertTrue(same(o[a]["majority_baseline"], row["majority_baseline"]))
                            n += 1
        self.assertEqual(n, len(rows))


if __name__ == "__main__":
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    ARGS.update(coordinator=sys.argv[1], eval=sys.argv[2], experiment=sys.argv[3])
    unittest.main(argv=sys.argv[:1], verbosity=1)
