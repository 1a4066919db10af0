#include "coordinator/app/run_identity.hpp"

#include <cmath>
#include <filesystem>

#include "coordinator/files/checkpoint_file.hpp"

namespace privflock {

namespace fs = std::filesystem;

std::string run_id_for(const std::string& dir) {
  const fs::path abs = fs::absolute(dir).lexically_normal();
  std::string name = abs.filename().string();
  if (name.empty()) name = "run";
  for (char& c : name)
    if (c == '\'' || c == '"') c = '_';
  return name + "-" + fnv1a_hex(abs.string()).substr(0, 8);
}

namespace {

idl::RunPhase idl_phase(RunPhase phase) {
  switch (phase) {
    case RunPhase::pretrain: return idl::PHASE_PRETRAINING;
    case RunPhase::initial:
    case RunPhase::evolve: return idl::PHASE_EVOLVING;
    case RunPhase::finished: return idl::PHASE_DONE;
  }
  return idl::PHASE_STARTING;
}

}  // namespace

idl::RunProgress to_progress(const RunStatus& st, const Experiment& exp, const std::string& host) {
  const ProgressSnapshot& p = st.snapshot;
  idl::RunProgress r;
  r.experiment_name(exp.name);
  r.phase(idl_phase(p.phase));
  r.generation(static_cast<std::uint32_t>(p.generation));
  r.generations_total(static_cast<std::uint32_t>(p.generations_total));
  r.batch_done(static_cast<std::uint32_t>(p.batch_done));
  r.batch_total(static_cast<std::uint32_t>(p.batch_total));
  r.flights_done(p.flights_done);
  r.flights_total(p.flights_total);
  r.flights_failed(st.flights_failed);
  r.flights_per_s(st.flights_per_s);
  r.best_flocking_loss(p.best_flocking);
  r.best_genetic_loss(p.best_genetic);
  r.best_privacy_loss(st.best_privacy);
  r.discriminator_loss(st.discriminator_loss);
  r.discriminator_accuracy(p.accuracy);
  r.eta_s(p.eta_s);
  r.coordinator_host(host);
  r.best_flocking_history(st.best_flocking_history);
  r.best_genetic_history(st.best_genetic_history);
  r.discriminator_held_out_accuracy(p.held_out_accuracy);
  return r;
}

idl::RunProgress starting_progress(const Experiment& exp, const std::string& host) {
  idl::RunProgress r;
  r.experiment_name(exp.name);
  r.phase(idl::PHASE_STARTING);
  r.generations_total(static_cast<std::uint32_t>(exp.ga.generations));
  r.flights_total(planned_flights(exp));
  // Not known yet: "-" on a monitor.
  r.best_flocking_loss(NAN);
  r.best_genetic_loss(NAN);
  r.best_privacy_loss(NAN);
  r.discriminator_loss(NAN);
  r.discriminator_accuracy(NAN);
  r.discriminator_held_out_accuracy(NAN);
  r.eta_s(-1);
  r.coordinator_host(host);
  return r;
}

}  // namespace privflock
