// Writes the fuzz targets' seed corpora (tests/fuzz/corpus/<target>/) with the
// project's own writers: valid files of every kind, and near-valid ones that
// break one rule each. Not run by the tests; rerun it when a format changes:
//
//   build/tests/fuzz/make_fuzz_corpus tests/fuzz/corpus
//
// Files found by fuzzing (crashes that were fixed) live next to these, named
// "finding-*", and are kept when the generator runs again.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <privflock_idl/flightPubSubTypes.h>
#include <privflock_idl/statusPubSubTypes.h>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/dds.hpp"
#include "common/wire.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/weights_file.hpp"
#include "coordinator/adversary/windows.hpp"
#include "coordinator/cluster/local_evaluator.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/files/npy.hpp"
#include "coordinator/run/run_loop.hpp"
#include "tests/fuzz/fuzz_idl_support.hpp"
#include "tests/fuzz/fuzz_nn_support.hpp"
#include "worker/simulator.hpp"

namespace fs = std::filesystem;
using namespace privflock;

namespace {

fs::path g_root;

void put(const std::string& target, const std::string& name, const std::string& bytes) {
  const fs::path dir = g_root / target;
  fs::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << bytes;
}

template <class PubSubType, class T>
std::string cdr(const T& sample) {
  PubSubType type;
  T copy = sample;
  eprosima::fastrtps::rtps::SerializedPayload_t p(type.getSerializedSizeProvider(&copy)());
  if (!type.serialize(&copy, &p)) throw std::runtime_error("cannot serialise a corpus sample");
  return std::string(reinterpret_cast<const char*>(p.data), p.length);
}

void experiments() {
  const char* t = "experiment";
  put(t, "defaults.json", to_json(Experiment{}).dump(2));
  put(t, "empty.json", "{}");
  put(t, "fuzz.json", fuzz::kRunExperiment);
  put(t, "tiny.json", R"({"name": "tiny", "seed": 5, "flight": {"flocking_s": 40, "settle_s": 10},
  "ga": {"population": 6, "generations": 8}, "discriminator": {"train_flights": 30}, "pretrain": {"flights": 12, "epochs": 5}})");
  put(t, "kinds.json", R"({"flight": {"trajectory": "chevron", "robot": {"mass_kg": 2, "drag_feedforward": false},
  "noise": {"observation_std_m": 0.1}}, "ga": {"selection": "tournament", "crossover": "sbx", "mutation": "polynomial",
  "population": 8}, "pretrain": {"trajectories": ["line", "sine"], "weights": "w.bin"}, "cluster": {"profile": "p.xml"}})");
  put(t, "near-overflow.json", R"({"flight": {"flocking_s": 1e309}})");
  put(t, "near-duplicate.json", R"({"ga": {"population": 4, "population": 6}})");
  put(t, "near-range.json", R"({"objective": {"weights": [1e308, 5, 0.5, 0.5, 0.5, 0.5, 0.0005, 1, 5], "gamma": 0}})");
  put(t, "near-rules.json", R"({"flight": {"control_hz": 7}, "ga": {"crossover": "sbx", "population": 9}})");
  put(t, "near-types.json", R"({"seed": -1, "flight": {"robots": 2.5, "trajectory": 3}, "name": ""})");
  put(t, "near-syntax.json", R"({"flight": {"robots": 5,, }})");
}

void npy() {
  const char* t = "npy";
  std::vector<float> x(2 * 3 * 3 * 3);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = 0.25f * static_cast<float>(i) - 3.0f;
  put(t, "windows.npy", encode_npy({2, 3, 3, 3}, x));
  put(t, "labels.npy", encode_npy({3}, std::vector<std::int32_t>{2, 0, 1}));
  put(t, "empty.npy", encode_npy({0, 3, 3, 3}, std::vector<float>{}));
  put(t, "scalar.npy", encode_npy({}, std::vector<std::int32_t>{42}));
  std::string v2 = encode_npy({4}, std::vector<float>{1, 2, 3, 4});  // as format 2.0: a 4-byte header length
  v2[6] = 2;
  v2.insert(10, std::string(2, '\0'));
  put(t, "v2.npy", v2);
  std::string fortran = encode_npy({2, 2}, std::vector<float>{1, 2, 3, 4});
  fortran.replace(fortran.find("False"), 5, "True ");
  put(t, "near-fortran.npy", fortran);
  std::string big_endian = encode_npy({2}, std::vector<float>{1, 2});
  big_endian[big_endian.find("<f4")] = '>';
  put(t, "near-big-endian.npy", big_endian);
  const std::string trunc = encode_npy({2, 3, 3, 3}, x);
  put(t, "near-truncated.npy", trunc.substr(0, trunc.size() - 4));
}

// A small trained network with its optimiser, and a training set of its windows.
struct SmallAdversary {
  Discriminator d{fuzz::small_shape(), TrainerOptions{}, 3};
  TrainingSet set{3, 3, 2, 500.0};
  SmallAdversary() {
    WindowSet w;
    w.robots = 3;
    w.samples = 3;
    for (int k = 0; k < 4; ++k) {
      for (int i = 0; i < 27; ++i) w.data.push_back(0.1f * static_cast<float>(i % 7) * static_cast<float>(k + 1));
      w.labels.push_back(k % 3);
    }
    set.add_windows(w);
    d.train_epoch(set.windows(), set.labels());
  }
};

void tensor_files() {
  SmallAdversary a;
  const std::string weights = encode_weights(a.d.network());
  const std::string sgd = encode_optimizer_state(a.d.optimizer(), a.d.network());
  const std::string wset = a.set.encode();
  for (const char* t : {"tensor_file", "weights_file"}) {
    put(t, "weights.bin", weights);
    put(t, "optimizer.bin", sgd);
    put(t, "training_set.bin", wset);
  }
  TensorFile f;
  f.magic = {'F', 'U', 'Z', 'Z', 'K', 'I', 'N', 'D'};
  f.version = 3;
  f.header = {1, -2, 1 << 20};
  const std::int32_t i32[] = {1, -1, 7};
  const std::int64_t i64 = -5;
  const float f32[] = {0.5f, -0.0f};
  f.tensors.push_back(Tensor::from_i32("ints", {3}, i32));
  f.tensors.push_back(Tensor::from_i64("scalar", {}, &i64));
  f.tensors.push_back(Tensor::from_f32("floats", {1, 2}, f32));
  f.tensors.push_back(Tensor::from_f32("empty", {0, 4}, f32));
  put("tensor_file", "kinds.bin", encode_tensor_file(f));
  // Near-valid weights: another shape's header; a NaN parameter.
  nn::DiscriminatorShape other = fuzz::small_shape();
  other.robots = 4;
  put("weights_file", "near-other-shape.bin", encode_weights(nn::DiscriminatorNet<float>(other)));
  nn::DiscriminatorNet<float> nan_net = decode_weights(weights, "w");
  nan_net.parameters()[0]->value[0] = std::nanf("");
  put("weights_file", "near-nan.bin", encode_weights(nan_net));
}

void checkpoints() {
  const char* t = "checkpoint_file";
  CheckpointFile c;
  c.state = {{"version", 2}, {"reals", {0.1, "nan", "-inf"}}, {"nested", {{"a", {1, 2, {{"b", nullptr}}}}}}};
  c.blobs["one"] = "abc";
  c.blobs["two"] = std::string(5, '\0');
  put(t, "small.ckpt", encode_checkpoint(c));
  put(t, "empty.ckpt", encode_checkpoint(CheckpointFile{}));
  SmallAdversary a;
  CheckpointFile adv;
  adv.blobs["weights"] = encode_weights(a.d.network());
  put(t, "blob.ckpt", encode_checkpoint(adv));
  std::string bad_json = encode_checkpoint(c);
  bad_json[bad_json.find("0.1")] = '1';  // checksum now wrong: the target repairs it
  put(t, "near-checksum.ckpt", bad_json);
}

// Runs fuzz_support.hpp's experiment to the end, keeping every distinct checkpoint it wrote.
void run_checkpoints() {
  const Experiment e = parse_experiment_text(fuzz::kRunExperiment);
  const fs::path dir = fs::temp_directory_path() / "privflock_fuzz_corpus_run";
  fs::remove_all(dir);
  std::vector<std::string> seen;
  {
    RunDirectory rd(dir.string(), nullptr);
    LocalEvaluator ev(1);
    ProgressDisplay display(false);
    RunLoop loop(e, rd, ev, display);
    loop.add_status_listener([&](const RunStatus&) {
      const fs::path ckpt = rd.checkpoint_path();
      if (!fs::exists(ckpt)) return;
      const std::string bytes = read_file(ckpt.string());
      if (seen.empty() || seen.back() != bytes) seen.push_back(bytes);
    });
    loop.run();
    const std::string last = read_file(rd.checkpoint_path());
    if (seen.empty() || seen.back() != last) seen.push_back(last);
  }
  fs::remove_all(dir);
  for (std::size_t i = 0; i < seen.size(); ++i) put("run_checkpoint", "run-" + std::to_string(i) + ".ckpt", seen[i]);
  CheckpointFile c = decode_checkpoint(seen.back(), "last");
  c.state["experiment_hash"] = "0000000000000000";
  put("run_checkpoint", "near-foreign.ckpt", encode_checkpoint(c));
  c = decode_checkpoint(seen.back(), "last");
  c.blobs.erase("observations");
  put("run_checkpoint", "near-no-observations.ckpt", encode_checkpoint(c));
}

void idl_samples() {
  const EvalTask& task = fuzz::sample_task();
  const FlightResult flown = simulate_flight(task.spec);
  idl::FlightResult ok = to_idl(flown);
  ok.run_id(fuzz::kRunId);
  ok.task_id(task.task_id);
  ok.attempt(1);
  ok.worker_id(fuzz::kWorker);
  ok.status(idl::RESULT_OK);
  // A FlightResults sample of worker w1 holding `one`.
  const auto results = [](const idl::FlightResult& one) {
    idl::FlightResults sample;
    sample.worker_id(fuzz::kWorker);
    sample.results().push_back(one);
    return cdr<idl::FlightResultsPubSubType>(sample);
  };
  const char* r = "flight_result";
  put(r, "ok.cdr", results(ok));
  idl::FlightResult err = ok;
  err.status(idl::RESULT_ERROR);
  err.error("invalid flight spec: spec.flight.robots must be in [2, 1000], got 1");
  err.observations({});
  put(r, "error.cdr", results(err));
  err.status(idl::RESULT_HANDED_BACK);
  put(r, "handed-back.cdr", results(err));
  idl::FlightResult nan_stats = ok;
  nan_stats.stats()[0] = std::nan("");
  put(r, "near-nan-stats.cdr", results(nan_stats));
  idl::FlightResult short_obs = ok;
  short_obs.observations().pop_back();
  put(r, "near-short-observations.cdr", results(short_obs));
  idl::FlightResult leader = ok;
  leader.leader_id(3);
  put(r, "near-leader.cdr", results(leader));
  {
    idl::FlightResults two;  // a held-back result and a hand-back in one sample
    two.worker_id(fuzz::kWorker);
    two.results().push_back(ok);
    err.status(idl::RESULT_HANDED_BACK);
    two.results().push_back(err);
    put(r, "two.cdr", cdr<idl::FlightResultsPubSubType>(two));
  }

  const char* s = "worker_status";
  idl::WorkerStatus st;
  st.worker_id(fuzz::kWorker);
  st.host("host-a");
  st.pid(1234);
  st.version("0.1.0");
  st.slots(2);
  st.free_slots(2);
  st.prefetch(1);
  st.accepting(3);
  st.sequence_number(5);
  st.state(idl::WORKER_IDLE);
  privflock::dds::set_key(st);
  st.calibration_digest(fuzz::kDigest);
  put(s, "idle.cdr", cdr<idl::WorkerStatusPubSubType>(st));
  st.calibration_digest(fuzz::kDigest ^ 1);
  put(s, "near-digest.cdr", cdr<idl::WorkerStatusPubSubType>(st));
  st.calibration_digest(fuzz::kDigest);
  st.busy(3);
  st.free_slots(0);
  st.accepting(0);
  st.state(idl::WORKER_BUSY);
  st.flights_done(40);
  st.flights_per_s(2.5);
  put(s, "busy.cdr", cdr<idl::WorkerStatusPubSubType>(st));
  st.state(idl::WORKER_STOPPED);
  put(s, "stopped.cdr", cdr<idl::WorkerStatusPubSubType>(st));
  st.state(idl::WORKER_IDLE);
  st.slots(0xffffffffu);
  st.prefetch(0xffffffffu);
  st.free_slots(0x80000000u);
  st.accepting(0xffffffffu);
  put(s, "near-huge.cdr", cdr<idl::WorkerStatusPubSubType>(st));

  // A FlightTasks sample addressed to the worker `one` names.
  const auto tasks = [](const idl::FlightTask& one) {
    idl::FlightTasks sample;
    sample.worker_id(one.worker_id());
    sample.tasks().push_back(one);
    return cdr<idl::FlightTasksPubSubType>(sample);
  };
  const char* k = "flight_task";
  idl::FlightTask ft;
  ft.run_id(fuzz::kRunId);
  ft.task_id(task.task_id);
  ft.worker_id(fuzz::kWorker);
  ft.attempt(1);
  ft.generation(1);
  ft.spec(to_idl(task.spec));
  put(k, "for-w1.cdr", tasks(ft));
  ft.worker_id("w2");
  put(k, "for-w2.cdr", tasks(ft));
  ft.worker_id(fuzz::kWorker);
  idl::FlightSpec bad = ft.spec();
  bad.flight_json(R"({"flocking_s": 1e309, "robots": 3, "robots": 4})");
  ft.spec(bad);
  put(k, "near-flight-json.cdr", tasks(ft));
  bad = to_idl(task.spec);
  bad.observation_hz(7);
  bad.genes({1, 2, 3});
  ft.spec(bad);
  put(k, "near-spec.cdr", tasks(ft));
  {
    idl::FlightTasks three;  // a bundle: a good task, a bad one, a good one
    three.worker_id(fuzz::kWorker);
    ft.spec(to_idl(task.spec));
    three.tasks().push_back(ft);
    ft.spec(bad);
    three.tasks().push_back(ft);
    ft.spec(to_idl(task.spec));
    ft.task_id(task.task_id + 1);
    three.tasks().push_back(ft);
    put(k, "three.cdr", cdr<idl::FlightTasksPubSubType>(three));
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_fuzz_corpus CORPUS_DIR (tests/fuzz/corpus)\n";
    return 2;
  }
  g_root = argv[1];
  fuzz::quiet_logs();
  experiments();
  npy();
  tensor_files();
  checkpoints();
  run_checkpoints();
  idl_samples();
  std::cout << "make_fuzz_corpus: wrote " << g_root.string() << "\n";
  return 0;
}
