#include "coordinator/nn/cross_entropy.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace privflock::nn {

template <class T>
CrossEntropyResult softmax_cross_entropy(const T* logits, const std::int32_t* labels, int classes,
                                         int batch, T* dlogits, double* loss) {
  CrossEntropyResult r;
  double total = 0;
  for (int b = 0; b < batch; ++b) {
    const T* z = logits + static_cast<std::size_t>(b) * classes;
    const int y = labels[b];
    if (y < 0 || y >= classes)
      throw std::out_of_range("softmax_cross_entropy: label " + std::to_string(y) + " not in [0, " +
                              std::to_string(classes) + ")");
    int arg = 0;
    for (int k = 1; k < classes; ++k)
      if (z[k] > z[arg]) arg = k;
    if (arg == y) ++r.correct;
    const double m = z[arg];
    double s = 0;
    for (int k = 0; k < classes; ++k) s += std::exp(static_cast<double>(z[k]) - m);
    const double lse = m + std::log(s);
    const double l = lse - static_cast<double>(z[y]);
    total += l;
    if (loss != nullptr) loss[b] = l;
    if (dlogits != nullptr) {
      T* g = dlogits + static_cast<std::size_t>(b) * classes;
      for (int k = 0; k < classes; ++k) {
        const double p = std::exp(static_cast<double>(z[k]) - lse);
        g[k] = static_cast<T>((p - (k == y ? 1.0 : 0.0)) / batch);
      }
    }
  }
  r.mean_loss = batch > 0 ? total / batch : 0.0;
  return r;
}

template <class T>
void softmax(const T* logits, int classes, int batch, T* probs) {
  for (int b = 0; b < batch; ++b) {
    const T* z = logits + static_cast<std::size_t>(b) * classes;
    T* p = probs + static_cast<std::size_t>(b) * classes;
    double m = z[0];
    for (int k = 1; k < classes; ++k) m = std::max(m, static_cast<double>(z[k]));
    double s = 0;
    for (int k = 0; k < classes; ++k) s += std::exp(static_cast<double>(z[k]) - m);
    for (int k = 0; k < classes; ++k) p[k] = static_cast<T>(std::exp(static_cast<double>(z[k]) - m) / s);
  }
}

template CrossEntropyResult softmax_cross_entropy<float>(const float*, const std::int32_t*, int, int,
                                                         float*, double*);
template CrossEntropyResult softmax_cross_entropy<double>(const double*, const std::int32_t*, int,
                                                          int, double*, double*);
template void softmax<float>(const float*, int, int, float*);
template void softmax<double>(const double*, int, int, double*);

}  // namespace privflock::nn
