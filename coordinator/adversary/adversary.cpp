#include "coordinator/adversary/adversary.hpp"

#include <bit>
#include <cmath>
#include <numbers>
#include <cstdio>
#include <stdexcept>

#include "common/atomic_file.hpp"  // fnv1a64
#include "common/json_codec.hpp"
#include "common/rng.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/weights_file.hpp"
#include "coordinator/adversary/windows.hpp"

namespace privflock {

struct Adversary::Impl {
  Impl(const DiscriminatorConfig& c, int n, std::uint64_t seed)
      : cfg(c),
        robots(n),
        samples(c.samples_per_window()),
        disc(fresh_network(c, n, seed), TrainerOptions::from_config(c), seed),
        archive(n, samples, c.train_flights, c.train_f_threshold),
        order_seed(derive_seed(seed, {2})) {}

  static std::unique_ptr<nn::Network<float>> fresh_network(const DiscriminatorConfig& c, int n, std::uint64_t seed) {
    Rng init(derive_seed(seed, {0}));
    return make_network(c, n, init);
  }

  // The windows of one flight as this adversary observes them: in index
  // order, or each in a random robot order drawn from a seed that depends on
  // the flight's observations, its leader and the adversary's seed only.
  WindowSet observed_windows(const FlightResult& r) const {
    WindowSet w = make_windows(r, samples);
    if (cfg.observation_order == ObservationOrder::shuffled && w.count() > 0) {
      const std::string_view bytes(reinterpret_cast<const char*>(r.observations.data()),
                                   r.observations.size() * sizeof(float));
      Rng rng(derive_seed(order_seed, {fnv1a64(bytes), static_cast<std::uint64_t>(r.leader_id)}));
      shuffle_robot_order(w, rng);
    }
    return w;
  }

  DiscriminatorConfig cfg;
  int robots, samples;
  Discriminator disc;
  TrainingSet archive;
  std::uint64_t order_seed;  // judged windows' robot orders
};

Adversary::Adversary(const DiscriminatorConfig& cfg, int robots, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(cfg, robots, seed)) {}

Adversary::~Adversary() = default;

DiscriminatorArchitecture Adversary::architecture() const { return impl_->disc.architecture(); }

ObservationOrder Adversary::observation_order() const { return impl_->cfg.observation_order; }

void Adversary::load_weights(const std::string& path) { load_weights_into(impl_->disc.model(), path); }

std::string Adversary::weights_bytes() const { return encode_weights(impl_->disc.model()); }

void Adversary::set_weights(const std::string& bytes, const std::string& source) {
  decode_weights_into(impl_->disc.model(), bytes, source);
}

int Adversary::window_count(const FlightResult& r) const { return make_windows(r, impl_->samples).count(); }

FlightScore Adversary::judge(const FlightResult& r, const ObjectiveConfig& objective) {
  return impl_->disc.score_flight(impl_->observed_windows(r), objective);
}

FlightScore Adversary::judge_windows(const WindowSet& w, const ObjectiveConfig& objective) {
  return impl_->disc.score_flight(w, objective);
}

WindowSet Adversary::windows_of(const std::vector<const FlightResult*>& flights) const {
  WindowSet all;
  all.robots = impl_->robots;
  all.samples = impl_->samples;
  for (const FlightResult* f : flights) {
    const WindowSet w = impl_->observed_windows(*f);
    all.data.insert(all.data.end(), w.data.begin(), w.data.end());
    all.labels.insert(all.labels.end(), w.labels.begin(), w.labels.end());
  }
  return all;
}

EpochStats Adversary::pretrain(const WindowSet& train, const PretrainConfig& pc,
                               const std::function<void(int, const EpochStats&)>& on_epoch) {
  Discriminator& disc = impl_->disc;
  const double base = impl_->cfg.learning_rate;
  EpochStats last;
  for (int e = 1; e <= pc.epochs && train.count() > 0; ++e) {
    double lr = base;
    if (pc.schedule == LearningRateSchedule::cosine)
      lr = pc.min_learning_rate + (base - pc.min_learning_rate) *
                                      (1.0 + std::cos(std::numbers::pi * (e - 1) / pc.epochs)) / 2.0;
    disc.optimizer().options().learning_rate = lr;
    last = disc.train_epoch(train.data, train.labels);
    if (on_epoch) on_epoch(e, last);
  }
  disc.optimizer().options().learning_rate = base;
  std::vector<std::vector<float>> zero;
  for (const auto& b : disc.optimizer().momentum_buffers()) zero.emplace_back(b.size(), 0.0f);
  disc.optimizer().set_state(std::move(zero), 0);
  return last;
}

double Adversary::accuracy_on(const WindowSet& windows) {
  if (windows.count() == 0) return std::nan("");
  return impl_->disc.evaluate(windows.data, windows.labels).accuracy;
}

void Adversary::archive_flight(const FlightResult& r) {
  if (r.status != FlightStatus::ok) return;
  impl_->archive.add_windows(make_windows(r, impl_->samples));
}

int Adversary::archived_flights() const { return impl_->archive.flight_count(); }

std::vector<int> Adversary::archive_labels() const { return impl_->archive.label_counts(); }

EpochStats Adversary::train_generation() {
  EpochStats last;
  if (impl_->archive.window_count() == 0) return last;
  for (int e = 0; e < impl_->cfg.epochs_per_generation; ++e)
    last = impl_->disc.train_epoch(impl_->archive.windows(), impl_->archive.labels());
  return last;
}

std::string Adversary::save_state() const {
  Impl& im = *impl_;
  CheckpointFile c;
  c.state = {{"rng", rng_state_to_json(im.disc.rng().state())}};
  c.blobs["weights"] = encode_weights(im.disc.model());
  c.blobs["optimizer"] = encode_optimizer_state(im.disc.optimizer(), im.disc.model());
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
  decode_weights_into(im.disc.model(), blob("weights"), "checkpoint");
  decode_optimizer_state(im.disc.optimizer(), im.disc.model(), blob("optimizer"), "checkpoint");
  TrainingSet archive = TrainingSet::decode(blob("archive"), "checkpoint");
  if (archive.robots() != im.robots || archive.samples() != im.samples)
    throw std::runtime_error("checkpoint archive holds windows of another shape");
  im.archive = std::move(archive);
  const auto rng = c.state.find("rng");
  if (rng == c.state.end()) throw std::runtime_error("adversary state lacks its RNG");
  try {
    im.disc.rng().set_state(rng_state_from_json(*rng, "adversary state: rng"));
  } catch (const CodecError& e) {
    throw std::runtime_error(e.what());
  }
}

}  // namespace privflock
