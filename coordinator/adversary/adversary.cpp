#include "coordinator/adversary/adversary.hpp"

#include <bit>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "common/rng.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/weights_file.hpp"
#include "coordinator/adversary/windows.hpp"

namespace privflock {

namespace {

nn::DiscriminatorShape shape_of(const DiscriminatorConfig& cfg, int robots) {
  nn::DiscriminatorShape s;
  s.robots = robots;
  s.samples = cfg.samples_per_window();
  s.channels = cfg.conv_channels;
  s.hidden = cfg.hidden;
  s.dropout = cfg.dropout;
  return s;
}

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// All windows of several flights in one set.
WindowSet pack(const std::vector<const FlightResult*>& flights, int robots, int samples) {
  WindowSet all;
  all.robots = robots;
  all.samples = samples;
  for (const FlightResult* f : flights) {
    const WindowSet w = make_windows(*f, samples);
    all.data.insert(all.data.end(), w.data.begin(), w.data.end());
    all.labels.insert(all.labels.end(), w.labels.begin(), w.labels.end());
  }
  return all;
}

}  // namespace

struct Adversary::Impl {
  Impl(const DiscriminatorConfig& c, int robots, std::uint64_t seed)
      : cfg(c),
        shape(shape_of(c, robots)),
        disc(shape, TrainerOptions::from_config(c), seed),
        archive(robots, shape.samples, c.train_flights, c.train_f_threshold) {}

  DiscriminatorConfig cfg;
  nn::DiscriminatorShape shape;
  Discriminator disc;
  TrainingSet archive;
};

Adversary::Adversary(const DiscriminatorConfig& cfg, int robots, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(cfg, robots, seed)) {}

Adversary::~Adversary() = default;

void Adversary::load_weights(const std::string& path) { load_weights_into(impl_->disc.network(), path); }

std::string Adversary::weights_bytes() const { return encode_weights(impl_->disc.network()); }

int Adversary::window_count(const FlightResult& r) const { return make_windows(r, impl_->shape.samples).count(); }

FlightJudgement Adversary::judge(const FlightResult& r) {
  const WindowSet w = make_windows(r, impl_->shape.samples);
  const FlightScore s = impl_->disc.score_flight(w, ObjectiveConfig{});
  return {s.mean_cross_entropy, s.accuracy, s.confidence, s.windows};
}

EpochReport Adversary::train_on(const std::vector<const FlightResult*>& flights, int epochs,
                                const std::function<void(int, const EpochReport&)>& on_epoch) {
  const WindowSet all = pack(flights, impl_->shape.robots, impl_->shape.samples);
  EpochReport last;
  if (all.count() == 0) return last;
  for (int e = 1; e <= epochs; ++e) {
    const EpochStats st = impl_->disc.train_epoch(all.data, all.labels);
    last = {st.mean_loss, st.accuracy, st.windows};
    if (on_epoch) on_epoch(e, last);
  }
  return last;
}

double Adversary::accuracy_on(const std::vector<const FlightResult*>& flights) {
  const WindowSet all = pack(flights, impl_->shape.robots, impl_->shape.samples);
  if (all.count() == 0) return std::nan("");
  return impl_->disc.evaluate(all.data, all.labels).accuracy;
}

void Adversary::archive_flight(const FlightResult& r) {
  if (r.status != FlightStatus::ok) return;
  impl_->archive.add_windows(make_windows(r, impl_->shape.samples));
}

int Adversary::archived_flights() const { return impl_->archive.flight_count(); }

EpochReport Adversary::train_generation() {
  EpochReport last;
  if (impl_->archive.window_count() == 0) return last;
  for (int e = 0; e < impl_->cfg.epochs_per_generation; ++e) {
    const EpochStats st = impl_->disc.train_epoch(impl_->archive.windows(), impl_->archive.labels());
    last = {st.mean_loss, st.accuracy, st.windows};
  }
  return last;
}

std::string Adversary::save_state() const {
  Impl& im = *impl_;
  CheckpointFile c;
  const Rng::State st = im.disc.rng().state();
  c.state = {{"rng", {hex64(st.words[0]), hex64(st.words[1]), hex64(st.words[2]), hex64(st.words[3])}},
             {"rng_has_spare", st.has_spare},
             {"rng_spare_bits", hex64(std::bit_cast<std::uint64_t>(st.spare))}};
  c.blobs["weights"] = encode_weights(im.disc.network());
  c.blobs["optimizer"] = encode_optimizer_state(im.disc.optimizer(), im.disc.network());
  c.blobs["archive"] = im.archive.encode();
  return encode_checkpoint(c);
}

void Adversary::restore_state(const std::string& bytes) {
  Impl& im = *impl_;
  const CheckpointFile c = decode_checkpoint(bytes, "adversary state");
  auto blob = [&](const char* name) -> const std::string& {
    auto it = c.blobs.find(name);
    if (it == c.blobs.end()) throw std::runtime_error(std::string("adversary state lacks \"") + name + "\"");
    return it->second;
  };
  decode_weights_into(im.disc.network(), blob("weights"), "checkpoint");
  decode_optimizer_state(im.disc.optimizer(), im.disc.network(), blob("optimizer"), "checkpoint");
  TrainingSet archive = TrainingSet::decode(blob("archive"), "checkpoint");
  if (archive.robots() != im.shape.robots || archive.samples() != im.shape.samples)
    throw std::runtime_error("checkpoint archive holds windows of another shape");
  im.archive = std::move(archive);
  try {
    Rng::State st{};
    const auto& words = c.state.at("rng");
    for (int i = 0; i < 4; ++i) st.words[i] = std::stoull(words.at(i).get<std::string>(), nullptr, 16);
    st.has_spare = c.state.at("rng_has_spare").get<bool>();
    st.spare = std::bit_cast<double>(
        static_cast<std::uint64_t>(std::stoull(c.state.at("rng_spare_bits").get<std::string>(), nullptr, 16)));
    im.disc.rng().set_state(st);
  } catch (const std::exception& e) {
    throw std::runtime_error(std::string("adversary state: bad rng: ") + e.what());
  }
}

}  // namespace privflock
