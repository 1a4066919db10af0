// flock-eval matrix: the paper's generalisation experiment. Discriminators
// D_pre (the first run's pretrained one) and each run's final discriminator
// judge fresh flights of each run's min-Υ champion, flown under that run's
// experiment (README "flock-eval").
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "tools/eval/eval_options.hpp"

namespace privflock::eval {

// The table as JSON: discriminators (rows), flight sets (columns) and, per σ²,
// cells[row][column] verdicts. Deterministic whatever o.threads. Throws
// InputError for a bad run, options, or weights that do not fit a run.
nlohmann::json evaluate_matrix(const std::vector<std::string>& run_dirs, const EvalOptions& o);

// One Markdown table per σ².
std::string matrix_markdown(const nlohmann::json& report);

}  // namespace privflock::eval
