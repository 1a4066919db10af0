#include "common/config.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <string_view>
#include <type_traits>
#include <utility>

#include <nlohmann/json.hpp>

namespace privflock {

using nlohmann::json;

int DiscriminatorConfig::samples_per_window() const {
  return static_cast<int>(std::lround(window_s * rate_hz)) + 1;
}

namespace {

template <class T>
struct is_vector : std::false_type {};
template <class T>
struct is_vector<std::vector<T>> : std::true_type {};

std::string json_type(const json& v) { return v.type_name(); }

std::string quote(const std::string& s) { return "\"" + s + "\""; }

std::string fmt(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::string join(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

// ---------------------------------------------------------------------------
// Reader: fills in the keys present in one JSON object, checking their types
// (ranges are validate()'s job). `complete` makes every key required.

class Reader {
 public:
  Reader(const json& j, std::string path, bool complete) : j_(j), path_(std::move(path)), complete_(complete) {
    if (!j_.is_object())
      throw ConfigError((path_.empty() ? "the experiment" : path_) + " must be an object, got " + json_type(j_));
  }

  template <class T, class Spec>
  void operator()(const char* key, T& field, const Spec&, const char*, const char*) {
    if (const json* v = find(key)) read(*v, join(path_, key), field);
  }

  template <class S>
  void operator()(const char* key, S& section, const char*) {
    if (const json* v = find(key)) {
      Reader r(*v, join(path_, key), complete_);
      S::visit(section, r);
      r.finish();
    }
  }

  // Rejects keys the visit did not ask for.
  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (!seen_.count(it.key())) {
        std::string known;
        for (const auto& k : seen_) known += (known.empty() ? "" : ", ") + k;
        throw ConfigError("unknown key " + quote(join(path_, it.key().c_str())) + " (known keys here: " + known + ")");
      }
    }
  }

 private:
  const json* find(const char* key) {
    seen_.insert(key);
    auto it = j_.find(key);
    if (it != j_.end()) return &*it;
    if (complete_) throw ConfigError(join(path_, key) + " is missing");
    return nullptr;
  }

  static bool is_integral(const json& v) {
    if (v.is_number_integer()) return true;
    if (v.is_number_float()) {
      const double d = v.get<double>();
      return std::isfinite(d) && d == std::floor(d);
    }
    return false;
  }

  static void read(const json& v, const std::string& p, double& out) {
    if (!v.is_number()) throw ConfigError(p + " must be a number, got " + json_type(v));
    out = v.get<double>();
    if (!std::isfinite(out)) throw ConfigError(p + " must be finite");
  }

  static void read(const json& v, const std::string& p, int& out) {
    if (!is_integral(v)) throw ConfigError(p + " must be an integer, got " + v.dump());
    const double d = v.get<double>();
    if (d < std::numeric_limits<int>::min() || d > std::numeric_limits<int>::max())
      throw ConfigError(p + " is out of range, got " + v.dump());
    out = static_cast<int>(v.get<long long>());
  }

  static void read(const json& v, const std::string& p, std::uint64_t& out) {
    if (v.is_number_unsigned()) {
      out = v.get<std::uint64_t>();
    } else if (v.is_number_integer() && v.get<long long>() >= 0) {
      out = static_cast<std::uint64_t>(v.get<long long>());
    } else {
      throw ConfigError(p + " must be a non-negative integer, got " + v.dump());
    }
  }

  static void read(const json& v, const std::string& p, bool& out) {
    if (!v.is_boolean()) throw ConfigError(p + " must be true or false, got " + v.dump());
    out = v.get<bool>();
  }

  static void read(const json& v, const std::string& p, std::string& out) {
    if (!v.is_string()) throw ConfigError(p + " must be a string, got " + json_type(v));
    out = v.get<std::string>();
  }

  template <NamedEnum E>
  static void read(const json& v, const std::string& p, E& out) {
    std::string name;
    read(v, p, name);
    out = from_string<E>(name, p);
  }

  static void read(const json& v, const std::string& p, std::vector<double>& out) {
    if (!v.is_array()) throw ConfigError(p + " must be an array of numbers, got " + json_type(v));
    out = read_elements<double>(v, p);
  }

  static void read(const json& v, const std::string& p, std::vector<TrajectoryKind>& out) {
    if (!v.is_array()) throw ConfigError(p + " must be an array of trajectory names, got " + json_type(v));
    out = read_elements<TrajectoryKind>(v, p);
  }

  template <class T>
  static std::vector<T> read_elements(const json& v, const std::string& p) {
    std::vector<T> r(v.size());
    for (std::size_t i = 0; i < v.size(); ++i) read(v[i], p + "[" + std::to_string(i) + "]", r[i]);
    return r;
  }

  const json& j_;
  std::string path_;
  bool complete_;
  std::set<std::string> seen_;
};

template <class S>
void read_into(const json& j, const std::string& path, bool complete, S& out) {
  Reader r(j, path, complete);
  S::visit(out, r);
  r.finish();
}

// ---------------------------------------------------------------------------
// Writer: every key of a section.

class Writer {
 public:
  explicit Writer(json& out) : out_(out) {}

  template <class T, class Spec>
  void operator()(const char* key, const T& field, const Spec&, const char*, const char*) {
    out_[key] = value(field);
  }

  template <class S>
  void operator()(const char* key, const S& section, const char*) {
    json j = json::object();
    Writer w(j);
    S::visit(section, w);
    out_[key] = std::move(j);
  }

 private:
  template <class T>
  static json value(const T& x) {
    if constexpr (NamedEnum<T>) {
      return to_string(x);
    } else if constexpr (is_vector<T>::value) {
      json a = json::array();
      for (const auto& e : x) a.push_back(value(e));
      return a;
    } else {
      return x;
    }
  }

  json& out_;
};

template <class S>
json write(const S& s) {
  json j = json::object();
  Writer w(j);
  S::visit(s, w);
  return j;
}

// ---------------------------------------------------------------------------
// Range checks: one place, used for parsed files and for structs built in code
// (e.g. a flight spec that arrived over DDS). A Range bound that names a
// sibling key takes that key's value.

void check(const std::string& path, double v, double lo, double hi, bool lo_open, bool hi_open) {
  const bool ok = std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
  if (!ok) {
    throw ConfigError(path + " must be in " + (lo_open ? "(" : "[") + fmt(lo) + ", " + fmt(hi) + (hi_open ? ")" : "]") +
                      ", got " + fmt(v));
  }
}

// The numeric values of one section, by key, for sibling bounds.
class SiblingValues {
 public:
  template <class T, class Spec>
  void operator()(const char* key, const T& field, const Spec&, const char*, const char*) {
    if constexpr (std::is_same_v<Spec, Range>) values_.emplace_back(key, static_cast<double>(field));
  }
  template <class S>
  void operator()(const char*, const S&, const char*) {}

  double at(const std::string& section, const Bound& b) const {
    if (!b.sibling) return b.value;
    for (const auto& [key, v] : values_)
      if (std::strcmp(key, b.sibling) == 0) return v;
    throw std::logic_error("config schema: " + join(section, b.sibling) + " is not a numeric key");
  }

 private:
  std::vector<std::pair<const char*, double>> values_;
};

template <class S>
void check_ranges(const S& s, const std::string& path);

class RangeChecker {
 public:
  RangeChecker(const std::string& path, const SiblingValues& siblings) : path_(path), siblings_(siblings) {}

  template <class T, class Spec>
  void operator()(const char* key, const T& field, const Spec& spec, const char*, const char*) {
    const std::string p = join(path_, key);
    if constexpr (std::is_same_v<Spec, Range>) {
      static_assert(std::is_arithmetic_v<T>, "Range is for numbers");
      check(p, static_cast<double>(field), siblings_.at(path_, spec.lo), siblings_.at(path_, spec.hi), spec.lo_open,
            spec.hi_open);
    } else if constexpr (std::is_same_v<Spec, Count>) {
      static_assert(is_vector<T>::value, "Count is for arrays");
      check_count(p, field.size(), spec);
      if constexpr (std::is_same_v<T, std::vector<double>>) {
        for (std::size_t i = 0; i < field.size(); ++i)
          check(p + "[" + std::to_string(i) + "]", field[i], -spec.limit, spec.limit, false, false);
      }
    } else if constexpr (std::is_same_v<Spec, Interval>) {
      static_assert(std::is_same_v<T, std::vector<double>>, "Interval is for a pair of numbers");
      check_interval(p, field, spec);
    } else if constexpr (std::is_same_v<Spec, NonEmpty>) {
      static_assert(std::is_same_v<T, std::string>, "NonEmpty is for strings");
      if (field.empty()) throw ConfigError(p + " must be a non-empty string");
    } else {
      static_assert(std::is_same_v<Spec, AnyValue> || std::is_same_v<Spec, Path>, "unknown spec");
      static_assert(!std::is_same_v<Spec, Path> || std::is_same_v<T, std::string>, "Path is for strings");
    }
  }

  template <class S>
  void operator()(const char* key, const S& section, const char*) {
    check_ranges(section, join(path_, key));
  }

 private:
  static void check_interval(const std::string& p, const std::vector<double>& v, const Interval& in) {
    if (v.size() != 2) throw ConfigError(p + " must be a pair [lo, hi], got " + std::to_string(v.size()) + " entries");
    for (std::size_t i = 0; i < 2; ++i) check(p + "[" + std::to_string(i) + "]", v[i], in.lo, in.hi, false, false);
    if (v[0] > v[1]) throw ConfigError(p + " must have lo <= hi, got [" + fmt(v[0]) + ", " + fmt(v[1]) + "]");
  }

  static void check_count(const std::string& p, std::size_t n, const Count& c) {
    if (c.min == c.max && n != c.min)
      throw ConfigError(p + " must have " + std::to_string(c.min) + " entries, got " + std::to_string(n));
    if (n < c.min)
      throw ConfigError(p + " must have at least " + std::to_string(c.min) + (c.min == 1 ? " entry" : " entries") +
                        ", got " + std::to_string(n));
    if (n > c.max)
      throw ConfigError(p + " must have at most " + std::to_string(c.max) + " entries, got " + std::to_string(n));
  }

  const std::string& path_;
  const SiblingValues& siblings_;
};

template <class S>
void check_ranges(const S& s, const std::string& path) {
  SiblingValues siblings;
  S::visit(s, siblings);
  RangeChecker checker(path, siblings);
  S::visit(s, checker);
}

// Checks `value` against the numeric Range of one key of a section (the
// key's own value is not used; bounds naming a sibling are not supported).
struct RangeOfKey {
  const char* key;
  double value;
  const std::string& path;
  template <class T, class Spec>
  void operator()(const char* k, const T&, const Spec& spec, const char*, const char*) const {
    if constexpr (std::is_same_v<Spec, Range>) {
      if (std::strcmp(k, key) != 0) return;
      if (spec.lo.sibling || spec.hi.sibling) throw std::logic_error("RangeOfKey: sibling bounds");
      check(path, value, spec.lo.value, spec.hi.value, spec.lo_open, spec.hi_open);
    }
  }
  template <class S>
  void operator()(const char*, const S&, const char*) const {}
};

// ---------------------------------------------------------------------------
// Cross-field rules: everything a single key's range cannot say. validate()
// runs them after every key's range has passed.

// True when `hz` divides `base_hz` into a whole number of steps.
bool divides(double base_hz, double hz) {
  const double ratio = base_hz / hz;
  return std::fabs(ratio - std::round(ratio)) < 1e-9 * ratio;
}

void check_divides(const std::string& path, double hz, const std::string& base_path, double base_hz) {
  if (!divides(base_hz, hz)) {
    throw ConfigError(path + " (" + fmt(hz) + " Hz) must divide " + base_path + " (" + fmt(base_hz) +
                      " Hz) into a whole number of steps");
  }
}

void flight_rules(const FlightConfig& f, const std::string& p) {
  check_divides(p + ".control_hz", f.control_hz, p + ".physics_hz", f.physics_hz);
  check_divides(p + ".sample_hz", f.sample_hz, p + ".physics_hz", f.physics_hz);
}

void ga_rules(const GaConfig& g) {
  if (g.crossover == Crossover::sbx && g.population % 2 != 0)
    throw ConfigError("ga.population must be even when crossover is \"sbx\", got " + std::to_string(g.population));
}

// Rules across sections: the discriminator's windows against the flight.
void experiment_rules(const Experiment& e) {
  const DiscriminatorConfig& d = e.discriminator;
  const FlightConfig& f = e.flight;
  check_divides("discriminator.rate_hz", d.rate_hz, "flight.physics_hz", f.physics_hz);
  const double samples = d.window_s * d.rate_hz;
  if (std::fabs(samples - std::round(samples)) > 1e-9)
    throw ConfigError("discriminator.window_s x discriminator.rate_hz must be a whole number of samples, got " +
                      fmt(samples));
  if (d.window_s > f.flocking_s - f.settle_s)
    throw ConfigError("discriminator.window_s (" + fmt(d.window_s) +
                      " s) must fit in the observed flight, flight.flocking_s - flight.settle_s = " +
                      fmt(f.flocking_s - f.settle_s) + " s");
  const PretrainConfig& pc = e.pretrain;
  if (pc.schedule == LearningRateSchedule::cosine && pc.min_learning_rate > d.learning_rate)
    throw ConfigError("pretrain.min_learning_rate (" + fmt(pc.min_learning_rate) +
                      ") must not exceed discriminator.learning_rate (" + fmt(d.learning_rate) + ")");
}

// ---------------------------------------------------------------------------
// parse_json_strict: nlohmann's SAX parser driving our own DOM builder, which
// knows the JSON path of every value, refuses a key an object already has, and
// turns every parser error (a number beyond a double's range included) into a
// ConfigError with that path and the line and column.

class StrictJsonBuilder {
 public:
  StrictJsonBuilder(std::string_view text, std::string root_path) : text_(text), root_path_(std::move(root_path)) {}

  json take() { return std::move(root_); }

  bool null() { return put(nullptr) != nullptr; }
  bool boolean(bool v) { return put(v) != nullptr; }
  bool number_integer(json::number_integer_t v) { return put(v) != nullptr; }
  bool number_unsigned(json::number_unsigned_t v) { return put(v) != nullptr; }
  bool number_float(json::number_float_t v, const std::string&) { return put(v) != nullptr; }
  bool string(std::string& v) { return put(std::move(v)) != nullptr; }
  bool binary(json::binary_t& v) { return put(json::binary(std::move(v))) != nullptr; }

  bool start_object(std::size_t) { return open(json::object()); }
  bool start_array(std::size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(std::string& k) {
    Frame& f = frames_.back();
    if (f.value->contains(k)) {
      f.key = k;
      f.has_key = true;
      throw ConfigError("duplicate key " + quote(k) + " at " + path() + " (every key may appear once per object)");
    }
    f.key = std::move(k);
    f.has_key = true;
    return true;
  }

  bool parse_error(std::size_t position, const std::string& token, const nlohmann::detail::exception& ex) {
    const std::string where = path();
    const std::string at = where.empty() ? "" : " at " + where;
    if (ex.id == 406) {  // out_of_range: a number beyond ±1.8e308
      const std::size_t start = position >= token.size() ? position - token.size() : 0;
      throw ConfigError("number " + token + at + " is outside the range of a double (" + line_column(start) + ")");
    }
    throw ConfigError("not valid JSON" + at + ": " + ex.what());
  }

 private:
  struct Frame {
    json* value;
    std::string key;       // objects: the key of the value being read
    bool has_key = false;  // objects: a key was read and its value not yet
  };

  // Nesting beyond this is refused: no experiment file needs it, and errors
  // quote values, which nlohmann prints recursively.
  static constexpr std::size_t kMaxDepth = 64;

  // Stores `v` where the parser is and returns it.
  json* put(json v) {
    if (frames_.empty()) {
      root_ = std::move(v);
      return &root_;
    }
    Frame& f = frames_.back();
    if (f.value->is_object()) {
      json& slot = (*f.value)[f.key];
      slot = std::move(v);
      f.has_key = false;
      return &slot;
    }
    f.value->push_back(std::move(v));
    return &f.value->back();
  }

  bool open(json container) {
    if (frames_.size() >= kMaxDepth)
      throw ConfigError("JSON nested deeper than " + std::to_string(kMaxDepth) + " levels at " + path());
    json* j = put(std::move(container));
    frames_.push_back({j, {}, false});
    return true;
  }

  bool close() {
    frames_.pop_back();
    return true;
  }

  // The JSON path of the value being read ("flight.robot.mass_kg", "objective.weights[3]").
  std::string path() const {
    std::string p = root_path_;
    for (std::size_t i = 0; i < frames_.size(); ++i) {
      const Frame& f = frames_[i];
      const bool innermost = i + 1 == frames_.size();
      if (f.value->is_object()) {
        if (innermost && !f.has_key) break;
        if (!p.empty()) p += '.';
        p += f.key;
      } else {
        const std::size_t n = f.value->size();
        if (!innermost && n == 0) break;
        p += '[';
        p += std::to_string(innermost ? n : n - 1);
        p += ']';
      }
    }
    return p;
  }

  // "line L, column C" of byte `offset`, both from 1.
  std::string line_column(std::size_t offset) const {
    offset = std::min(offset, text_.size());
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < offset; ++i) {
      if (text_[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    return "line " + std::to_string(line) + ", column " + std::to_string(column);
  }

  std::string_view text_;
  std::string root_path_;
  json root_;
  std::vector<Frame> frames_;
};

// ---------------------------------------------------------------------------
// load_experiment: Path keys name files relative to the experiment's folder.

class PathResolver {
 public:
  explicit PathResolver(std::filesystem::path base) : base_(std::move(base)) {}

  template <class T, class Spec>
  void operator()(const char*, T& field, const Spec&, const char*, const char*) {
    if constexpr (std::is_same_v<Spec, Path>) {
      if (!field.empty() && std::filesystem::path(field).is_relative())
        field = (base_ / field).lexically_normal().string();
    }
  }

  template <class S>
  void operator()(const char*, S& section, const char*) {
    S::visit(section, *this);
  }

 private:
  std::filesystem::path base_;
};

}  // namespace

// ---------------------------------------------------------------------------

void validate(const FlightConfig& f, const std::string& path) {
  check_ranges(f, path);
  flight_rules(f, path);
}

void validate(const GaConfig& g) {
  check_ranges(g, "ga");
  ga_rules(g);
}

void validate(const Experiment& e) {
  check_ranges(e, "");
  flight_rules(e.flight, "flight");
  ga_rules(e.ga);
  experiment_rules(e);
}

void check_observation_rate(double hz, const std::string& path) {
  RangeOfKey checker{"rate_hz", hz, path};
  const DiscriminatorConfig schema;
  DiscriminatorConfig::visit(schema, checker);
}

FlightConfig parse_flight(const json& j, const std::string& path) {
  FlightConfig f;
  read_into(j, path, false, f);
  validate(f, path);
  return f;
}

GaConfig ga_config_from_json(const json& j, const std::string& path) {
  GaConfig g;
  read_into(j, path, true, g);
  return g;
}

std::uint64_t planned_flights(const Experiment& e) {
  const std::uint64_t pre = e.pretrain.weights.empty() ? static_cast<std::uint64_t>(e.pretrain.flights) : 0;
  return pre + static_cast<std::uint64_t>(e.ga.population) * static_cast<std::uint64_t>(e.ga.generations + 1);
}

Experiment parse_experiment(const json& j) {
  Experiment e;
  read_into(j, "", false, e);
  validate(e);
  return e;
}

json parse_json_strict(std::string_view text, const std::string& path) {
  StrictJsonBuilder builder(text, path);
  json::sax_parse(text.begin(), text.end(), &builder);
  return builder.take();
}

Experiment parse_experiment_text(std::string_view text) { return parse_experiment(parse_json_strict(text)); }

Experiment load_experiment(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(path + ": cannot open experiment file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad() || std::filesystem::is_directory(path)) throw ConfigError(path + ": cannot read experiment file");
  Experiment e;
  try {
    e = parse_experiment_text(text.str());
  } catch (const ConfigError& err) {
    throw ConfigError(path + ": " + err.what());
  }
  PathResolver resolve(std::filesystem::path(path).parent_path());
  Experiment::visit(e, resolve);
  return e;
}

json to_json(const Experiment& e) { return write(e); }
json to_json(const FlightConfig& f) { return write(f); }
json to_json(const GaConfig& g) { return write(g); }

}  // namespace privflock
