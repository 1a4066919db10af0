// flock-eval champions: a run's min-F champion, min-Υ champion and final
// population's best, re-flown on fresh seeds and judged by the run's final
// discriminator, its pretrained one and a retrained adversary (README
// "flock-eval").
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "tools/eval/eval_options.hpp"

namespace privflock::eval {

// The report as JSON (deterministic for given options, whatever o.threads).
// Throws InputError for a bad run directory or options.
nlohmann::json evaluate_champions(const std::string& run_dir, const EvalOptions& o);

// The report's accuracies as Markdown tables, one row per controller and σ².
std::string champions_markdown(const nlohmann::json& report);

}  // namespace privflock::eval
