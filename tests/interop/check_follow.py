#!/usr/bin/python3
"""Checks what a Cyclone DDS follower (cyclone_peer follow) read during a run
against the run's directory: every field of every task, result, worker status
and run progress sample it took on the privflock topics.

  check_follow.py FOLLOW.jsonl RUN_DIR --worker ID --worker-pid PID
                  --worker-build-id BUILD --host HOST
                  [--ignore-worker ID]... [--ignore-run ID]... [--run-id ID]

The run's only worker is ID (pid PID, build BUILD, on HOST). Doubles are
compared exactly (the follower prints 17 significant digits). Exits 1 naming
every disagreement, 2 on a usage error."""
import argparse
import json
import os
import sys

STATS = [  # FlightResult.stats order (common/wire.cpp) -> where flights.jsonl keeps the value
    ("metrics", "alignment_mean"), ("metrics", "alignment_var"), ("extras", "speed_mean_mps"),
    ("metrics", "speed_var"), ("extras", "spacing_mean_m"), ("metrics", "spacing_var"),
    ("metrics", "spacing_var_mean"), ("metrics", "tracking_error_mean_m"), ("metrics", "tracking_error_var"),
    ("extras", "min_separation_m"), ("extras", "connected_fraction"), ("extras", "first_crash_s"),
    ("extras", "collisions"), ("extras", "contact_steps"), ("extras", "crashed_robots"), ("extras", "leader_crashed"),
]
WORKER_IDLE, WORKER_BUSY, WORKER_DRAINING, WORKER_STOPPED = range(4)
PHASE_STARTING, PHASE_PRETRAINING, PHASE_EVOLVING, PHASE_FINISHING, PHASE_DONE = range(5)


def fnv1a(data, bits):
    offset, prime = {64: (0xcbf29ce484222325, 0x100000001b3),
                     128: (0x6c62272e07bb014262b821756295c58d, (1 << 88) | 0x13b)}[bits]
    h = offset
    for b in data:
        h = ((h ^ b) * prime) % (1 << bits)
    return h


def status_key(ident):  # idl/status.idl: FNV-1a 128 of the id, most significant byte first
    return "%032x" % fnv1a(ident.encode(), 128)


def run_id_for(run_dir):  # coordinator/app/run_identity.cpp run_id_for()
    path = os.path.normpath(os.path.abspath(run_dir))
    return os.path.basename(path) + "-" + ("%016x" % fnv1a(path.encode(), 64))[:8]


class Checker:
    def __init__(self):
        self.problems = []
        self.checked = 0

    def eq(self, what, got, want):
        self.checked += 1
        if got != want or type(got) is not type(want) and not (isinstance(got, (int, float)) and isinstance(want, (int, float))):
            self.problems.append(f"{what}: Cyclone read {got!r}, the run directory says {want!r}")

    def true(self, what, cond):
        self.checked += 1
        if not cond:
            self.problems.append(what)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("follow")
    ap.add_argument("run_dir")
    ap.add_argument("--worker", required=True)
    ap.add_argument("--worker-pid", type=int, required=True)
    ap.add_argument("--worker-build-id", required=True)
    ap.add_argument("--host", required=True)
    ap.add_argument("--ignore-worker", action="append", default=[])
    ap.add_argument("--ignore-run", action="append", default=[])
    ap.add_argument("--run-id", help="the run's id (default: the one the coordinator derives from RUN_DIR)")
    a = ap.parse_args()

    c = Checker()
    records = [json.loads(line) for line in open(a.follow)]
    rd = a.run_dir
    experiment = json.load(open(os.path.join(rd, "experiment.json")))
    summary = json.load(open(os.path.join(rd, "summary.json")))
    flights = [json.loads(line) for line in open(os.path.join(rd, "flights.jsonl"))]
    gens = [json.loads(line) for line in open(os.path.join(rd, "generations.jsonl"))]
    run_id = a.run_id or run_id_for(rd)
    flight_section = experiment["flight"]
    by_task = {f["task_id"]: f for f in flights}
    c.eq("flights.jsonl task ids are unique", len(by_task), len(flights))

    def topic(name):
        return [r for r in records if r["topic"] == name]

    # ---- tasks: one per attempt of every flight, as the run recorded it ----
    tasks = [t for t in topic("tasks") if t["run_id"] not in a.ignore_run]
    attempts = {}
    for t in tasks:
        what = f"task {t['task_id']} attempt {t['attempt']}"
        c.eq(f"{what}: run_id", t["run_id"], run_id)
        f = by_task.get(t["task_id"])
        if f is None:
            c.true(f"{what}: not in flights.jsonl", False)
            continue
        attempts.setdefault(t["task_id"], []).append(t["attempt"])
        c.eq(f"{what}: worker_id", t["worker_id"], a.worker)
        c.eq(f"{what}: generation", t["generation"], f["generation"])
        c.eq(f"{what}: index", t["index"], f["index"])
        c.eq(f"{what}: seed", t["seed"], f["seed"])
        c.eq(f"{what}: genes", t["genes"], f["genes"])
        c.true(f"{what}: leader_id {t['leader_id']} is neither -1 nor the flight's leader {f['leader']}",
               t["leader_id"] in (-1, f["leader"]))
        c.eq(f"{what}: observation_hz", t["observation_hz"], experiment["discriminator"]["rate_hz"])
        spec = json.loads(t["flight_json"])
        c.eq(f"{what}: flight_json trajectory", spec.get("trajectory"), f["trajectory"])
        for k, v in flight_section.items():
            if k not in ("trajectory", "trajectory_shape"):  # chosen per flight (phase and genes)
                c.eq(f"{what}: flight_json {k}", spec.get(k), v)
        c.eq(f"{what}: flight_json keys", sorted(spec), sorted(flight_section))
    for task_id, f in by_task.items():
        c.eq(f"task {task_id}: attempts seen", sorted(attempts.get(task_id, [])), list(range(1, f["attempts"] + 1)))

    # ---- results: the final attempt of every flight carries what flights.jsonl holds ----
    results = [r for r in topic("results") if r["run_id"] not in a.ignore_run]
    final = {}
    for r in results:
        what = f"result {r['task_id']} attempt {r['attempt']}"
        c.eq(f"{what}: run_id", r["run_id"], run_id)
        c.eq(f"{what}: worker_id", r["worker_id"], a.worker)
        f = by_task.get(r["task_id"])
        if f is None:
            c.true(f"{what}: not in flights.jsonl", False)
            continue
        if r["attempt"] == f["attempts"]:
            final[r["task_id"]] = r
    for task_id, f in by_task.items():
        r = final.get(task_id)
        what = f"result {task_id}"
        if r is None:
            c.true(f"{what}: the final attempt's result was not seen", False)
            continue
        c.eq(f"{what}: status", r["status"], 0 if f["status"] == "ok" else 1)
        c.eq(f"{what}: error", r["error"], f.get("error", ""))
        c.eq(f"{what}: leader_id", r["leader_id"], f["leader"])
        c.eq(f"{what}: wall_time_s", r["wall_time_s"], f["wall_time_s"])
        c.eq(f"{what}: robots", r["robots"], flight_section["robots"])
        c.true(f"{what}: observation_samples {r['observation_samples']} is not positive", r["observation_samples"] > 0)
        c.eq(f"{what}: observations count", r["observations_count"], r["observation_samples"] * r["robots"] * 3)
        c.eq(f"{what}: stats count", len(r["stats"]), len(STATS))
        for (section, key), got in zip(STATS, r["stats"]):
            want = f[section][key]
            if key == "first_crash_s" and want is None:
                want = -1.0  # no crash
            if isinstance(want, bool):
                want = 1.0 if want else 0.0
            c.eq(f"{what}: stats {key}", got, want)

    # ---- worker status: the bridged worker, from its first status to its dispose ----
    own_key = status_key(a.worker)
    statuses = [s for s in topic("workers") if s["valid"] and s["worker_id"] not in a.ignore_worker]
    c.true("no worker status seen", statuses)
    seq = flights_done = -1
    for s in statuses:
        what = f"status #{s['sequence_number']}"
        c.eq(f"{what}: worker_id", s["worker_id"], a.worker)
        c.eq(f"{what}: worker_key", s["worker_key"], own_key)
        c.eq(f"{what}: key_ok", s["key_ok"], True)
        c.eq(f"{what}: host", s["host"], a.host)
        c.eq(f"{what}: pid", s["pid"], a.worker_pid)
        c.eq(f"{what}: build_id", s["build_id"], a.worker_build_id)
        c.eq(f"{what}: version", s["version"], a.worker_build_id.split("+")[0])
        c.true(f"{what}: sequence_number did not increase ({seq} -> {s['sequence_number']})", s["sequence_number"] > seq)
        c.true(f"{what}: flights_done went down ({flights_done} -> {s['flights_done']})", s["flights_done"] >= flights_done)
        seq, flights_done = s["sequence_number"], s["flights_done"]
        c.eq(f"{what}: flights_failed", s["flights_failed"], 0)
        stopping = s["state"] in (WORKER_DRAINING, WORKER_STOPPED)
        room = s["slots"] + s["prefetch"] - s["busy"]
        c.true(f"{what}: busy {s['busy']} exceeds slots + prefetch", room >= 0)
        c.eq(f"{what}: accepting", s["accepting"], 0 if stopping else room)
        c.eq(f"{what}: free_slots", s["free_slots"], 0 if stopping else max(0, s["slots"] - s["busy"]))
        if s["state"] in (WORKER_IDLE, WORKER_BUSY):
            c.eq(f"{what}: state", s["state"], WORKER_BUSY if s["busy"] else WORKER_IDLE)
        c.true(f"{what}: flights_per_s {s['flights_per_s']} is negative", s["flights_per_s"] >= 0)
    if statuses:
        c.eq("last status: state", statuses[-1]["state"], WORKER_STOPPED)
        c.eq("last status: flights_done", statuses[-1]["flights_done"], summary["flights_done"])
        c.eq("slots", {s["slots"] for s in statuses}, {statuses[0]["slots"]})
    disposes = [s for s in topic("workers") if not s["valid"] and s["instance_state"] == "disposed"]
    c.true(f"the worker's dispose (key {own_key}) was not seen", any(s["worker_key"] == own_key for s in disposes))
    for ignored in a.ignore_worker:  # published with a wrong key: the follower must say so
        bad = [s for s in topic("workers") if s["valid"] and s["worker_id"] == ignored]
        c.true(f"{ignored}: its wrong key was not noticed", bad and all(not s["key_ok"] for s in bad))

    # ---- run progress: every sample consistent with the run's records ----
    progress = [p for p in topic("progress") if p["valid"] and p["run_id"] not in a.ignore_run]
    c.true("no run progress seen", progress)
    f_hist = [g["champions"]["min_F"]["F"] for g in gens]
    y_hist = [g["best"]["Y"] for g in gens]
    last = {"flights_done": -1, "generation": -1, "phase": -1}
    seen_generation = set()
    for i, p in enumerate(progress):
        what = f"progress sample {i}"
        c.eq(f"{what}: run_id", p["run_id"], run_id)
        c.eq(f"{what}: run_key", p["run_key"], status_key(run_id))
        c.eq(f"{what}: key_ok", p["key_ok"], True)
        c.eq(f"{what}: experiment_name", p["experiment_name"], experiment["name"])
        c.eq(f"{what}: coordinator_host", p["coordinator_host"], a.host)
        c.eq(f"{what}: generations_total", p["generations_total"], summary["generations"])
        c.eq(f"{what}: flights_total", p["flights_total"], len(flights))
        c.eq(f"{what}: flights_failed", p["flights_failed"], 0)
        for k in ("flights_done", "generation", "phase"):
            c.true(f"{what}: {k} went down ({last[k]} -> {p[k]})", p[k] >= last[k])
            last[k] = p[k]
        c.true(f"{what}: batch_done {p['batch_done']} > batch_total {p['batch_total']}", p["batch_done"] <= p["batch_total"])
        h = len(p["best_flocking_history"])
        c.eq(f"{what}: best_flocking_history", p["best_flocking_history"], f_hist[:h])
        c.eq(f"{what}: best_genetic_history", p["best_genetic_history"], y_hist[:h])
        c.eq(f"{what}: history lengths", len(p["best_genetic_history"]), h)
        if h:
            g = gens[h - 1]
            c.eq(f"{what}: best_flocking_loss", p["best_flocking_loss"], f_hist[h - 1])
            c.eq(f"{what}: best_genetic_loss", p["best_genetic_loss"], y_hist[h - 1])
            if p["flights_done"] == g["flights_done"]:  # published when generation h-1 was recorded
                seen_generation.add(h - 1)
                c.eq(f"{what}: best_privacy_loss", p["best_privacy_loss"], g["best"]["P"])
                c.eq(f"{what}: discriminator_loss", p["discriminator_loss"], g["discriminator"]["loss"])
                c.eq(f"{what}: discriminator_accuracy", p["discriminator_accuracy"], g["discriminator"]["accuracy"])
                c.eq(f"{what}: discriminator_held_out_accuracy", p["discriminator_held_out_accuracy"],
                     g["discriminator"]["held_out_accuracy"])
    c.eq("generations whose recorded figures a progress sample carried", sorted(seen_generation), list(range(len(gens))))
    if progress:
        end = progress[-1]
        c.eq("final progress: phase", end["phase"], PHASE_DONE)
        c.eq("final progress: flights_done", end["flights_done"], summary["flights_done"])
        c.eq("final progress: generation", end["generation"], summary["generations"])
        c.eq("final progress: discriminator_accuracy", end["discriminator_accuracy"], summary["discriminator"]["accuracy"])
        c.eq("final progress: eta_s", end["eta_s"], 0)
        c.eq("final progress: history", len(end["best_genetic_history"]), len(gens))

    # ---- every topic was matched and read ----
    s = [r for r in records if r["topic"] == "summary"]
    c.eq("summary lines", len(s), 1)
    if s:
        for t in ("tasks", "results", "workers", "progress"):
            c.true(f"no {t} writer matched", s[0][f"{t}_writers_matched_total"] >= 1)
            c.true(f"no {t} sample read", s[0][f"{t}_samples"] >= 1)

    print(f"check_follow: {len(tasks)} tasks, {len(results)} results, {len(statuses)} statuses, "
          f"{len(progress)} progress samples; {c.checked} field checks, {len(c.problems)} disagreements")
    if c.problems:
        for p in c.problems[:50]:
            print("  " + p, file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
