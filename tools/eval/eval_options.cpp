#include "tools/eval/eval_options.hpp"

#include <cmath>
#include <string>

#include "tools/eval/run_source.hpp"

namespace privflock::eval {

void validate(const EvalOptions& o) {
  if (o.flights < 2) throw InputError("--flights must be at least 2 (a retrained adversary needs a training and a test flight), got " + std::to_string(o.flights));
  if (o.noise.empty()) throw InputError("--noise: no σ² given");
  for (double s : o.noise)
    if (!std::isfinite(s) || s < 0) throw InputError("--noise: σ² must be a finite number >= 0, got " + std::to_string(s));
  if (!(o.train_fraction > 0 && o.train_fraction < 1))
    throw InputError("--train-fraction must be in (0, 1), got " + std::to_string(o.train_fraction));
}

int retrain_epochs(const EvalOptions& o, const Experiment& e) { return o.epochs >= 0 ? o.epochs : e.pretrain.epochs; }

DiscriminatorArchitecture retrain_architecture(const EvalOptions& o, const Experiment& e) {
  return o.architecture.value_or(e.discriminator.architecture);
}

}  // namespace privflock::eval
