// A finished (or running) co-optimisation's run directory as flock-eval reads
// it: the resolved experiment, the controllers worth re-flying and the
// discriminators' weights files (README "The run directory").
#pragma once

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config.hpp"
#include "coordinator/adversary/adversary.hpp"

namespace privflock::eval {

// Bad input (a missing file, a run without champions, weights that do not
// fit the experiment, a bad option): flock-eval exits 2 with what() naming it.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Controller {
  std::string role;           // "min_F", "min_Y" (the run's champions) or "final_best"
  std::vector<double> genes;  // 16, schema order, within the GA's bounds
  nlohmann::json recorded;    // what the run recorded of it (F, P, Y, generation, ...)
};

struct RunSource {
  std::string dir;
  Experiment experiment;                 // experiment.json
  std::vector<Controller> controllers;   // min_F, min_Y, final_best, in this order
  std::string champions_from;            // "summary.json", or "generations.jsonl" for a run without one
  std::string final_weights;             // dir/discriminator.bin
  std::string pretrained_weights;        // dir/pretrained.bin, "" when the run has none
};

// Reads `dir`. The controllers come from summary.json (champion_min_F,
// champion_min_Y, best) or, without one, from the last line of
// generations.jsonl (champions.min_F, champions.min_Y, best). Throws
// InputError naming the directory and what is missing or malformed.
RunSource load_run(const std::string& dir);

// The controller with `role`; throws std::logic_error if there is none.
const Controller& controller(const RunSource& run, const std::string& role);

// An adversary of `e`'s discriminator (architecture and hyper-parameters)
// with the weights of `path`; throws InputError naming the file and both
// shapes when they do not fit `e` (another N, C, channel or hidden count), or the file is bad.
std::unique_ptr<Adversary> load_discriminator(const Experiment& e, const std::string& path);

}  // namespace privflock::eval
