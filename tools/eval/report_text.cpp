#include "tools/eval/report_text.hpp"

#include <cstdio>

namespace privflock::eval {

std::string percent(double share) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", 100.0 * share);
  return buf;
}

std::string percent(const nlohmann::json& share) { return share.is_number() ? percent(share.get<double>()) : "–"; }

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

std::string f_text(const nlohmann::json& f) {
  auto n = [](const nlohmann::json& v) { return v.is_number() ? number_text(v.get<double>()) : std::string("–"); };
  return n(f["median"]) + " [" + n(f["q25"]) + ", " + n(f["q75"]) + "]";
}

std::string verdict_text(const nlohmann::json& v) {
  if (v.is_null() || !v["accuracy"].is_number()) return "–";
  return percent(v["accuracy"]) + " [" + percent(v["wilson95"][0]) + "–" + percent(v["wilson95"][1]) +
         "] n=" + std::to_string(v["windows"].get<int>()) + " (" + std::to_string(v["flights"].get<int>()) + ")";
}

}  // namespace privflock::eval
