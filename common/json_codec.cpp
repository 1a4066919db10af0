#include "common/json_codec.hpp"

#include <bit>
#include <cmath>
#include <limits>

namespace privflock {

using json = nlohmann::json;

namespace {

[[noreturn]] void bad(const std::string& what, const std::string& why) { throw CodecError(what + " " + why); }

}  // namespace

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

double number_or_nan(const json& j, const std::string& what) {
  if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!j.is_number()) bad(what, "must be a number or null, got " + j.dump());
  return j.get<double>();
}

json exact_real(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return v;
}

double exact_real_from(const json& j, const std::string& what) {
  if (j.is_number()) return j.get<double>();
  if (j.is_string()) {
    const std::string& s = j.get_ref<const std::string&>();
    if (s == "nan") return std::numeric_limits<double>::quiet_NaN();
    if (s == "inf") return std::numeric_limits<double>::infinity();
    if (s == "-inf") return -std::numeric_limits<double>::infinity();
  }
  bad(what, "must be a number or \"nan\"/\"inf\"/\"-inf\", got " + j.dump());
}

std::string hex64(std::uint64_t v) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s = "0x0000000000000000";
  for (int i = 17; i >= 2; --i, v >>= 4) s[static_cast<std::size_t>(i)] = kDigits[v & 0xf];
  return s;
}

std::uint64_t hex64_from(const json& j, const std::string& what) {
  if (!j.is_string()) bad(what, "must be a hex string, got " + j.dump());
  const std::string& s = j.get_ref<const std::string&>();
  if (s.size() != 18 || s.compare(0, 2, "0x") != 0) bad(what, "must look like 0x + 16 hex digits, got " + s);
  std::uint64_t v = 0;
  for (std::size_t i = 2; i < s.size(); ++i) {
    const char c = s[i];
    const int d = c >= '0' && c <= '9' ? c - '0' : c >= 'a' && c <= 'f' ? c - 'a' + 10 : c >= 'A' && c <= 'F' ? c - 'A' + 10 : -1;
    if (d < 0) bad(what, "must look like 0x + 16 hex digits, got " + s);
    v = (v << 4) | static_cast<std::uint64_t>(d);
  }
  return v;
}

json rng_state_to_json(const Rng::State& st) {
  return {{"words", {hex64(st.words[0]), hex64(st.words[1]), hex64(st.words[2]), hex64(st.words[3])}},
          {"has_spare", st.has_spare},
          {"spare_bits", hex64(std::bit_cast<std::uint64_t>(st.spare))}};
}

Rng::State rng_state_from_json(const json& j, const std::string& what) {
  if (!j.is_object()) bad(what, "must be an object, got " + j.dump());
  Rng::State st{};
  const auto words = j.find("words");
  if (words == j.end() || !words->is_array() || words->size() != 4) bad(what + ".words", "must be an array of 4 hex strings");
  for (std::size_t i = 0; i < 4; ++i) st.words[i] = hex64_from((*words)[i], what + ".words[" + std::to_string(i) + "]");
  const auto has_spare = j.find("has_spare");
  if (has_spare == j.end() || !has_spare->is_boolean()) bad(what + ".has_spare", "must be true or false");
  st.has_spare = has_spare->get<bool>();
  const auto spare = j.find("spare_bits");
  if (spare == j.end()) bad(what + ".spare_bits", "is missing");
  st.spare = std::bit_cast<double>(hex64_from(*spare, what + ".spare_bits"));
  return st;
}

}  // namespace privflock
