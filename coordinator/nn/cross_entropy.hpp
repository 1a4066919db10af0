// Softmax cross-entropy over logits (K × B), PyTorch's nn.CrossEntropyLoss
// with mean reduction.
#pragma once

#include <cstdint>

#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

struct CrossEntropyResult {
  double mean_loss = 0;  // mean over the batch of −log softmax(logits)[label]
  int correct = 0;       // samples whose argmax (first maximum) equals the label
};

// logits: (K × B) column-major. labels: B values in [0, K) (throws
// std::out_of_range otherwise). If dlogits is not null it receives
// d(mean loss)/d(logits) = (softmax − onehot) / B. If loss is not null it
// receives each sample's loss (B values).
template <class T>
CrossEntropyResult softmax_cross_entropy(const T* logits, const std::int32_t* labels, int classes,
                                         int batch, T* dlogits, double* loss = nullptr);

// probs (K × B) = softmax of each column of logits (K × B).
template <class T>
void softmax(const T* logits, int classes, int batch, T* probs);

}  // namespace privflock::nn
