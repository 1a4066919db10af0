// Text pieces of flock-eval's Markdown tables.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

namespace privflock::eval {

// 0.4567 → "45.7"; null → "–".
std::string percent(double share);
std::string percent(const nlohmann::json& share);
// A short number ("0.25", "4", "-0.213").
std::string number_text(double v);
// A flocking summary's F: "median [q25, q75]".
std::string f_text(const nlohmann::json& f);
// A verdict: "45.7 [40.1–51.4] n=630 (30)"; null → "–".
std::string verdict_text(const nlohmann::json& verdict);

}  // namespace privflock::eval
