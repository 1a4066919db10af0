// The discriminator's weights file and optimiser-state file, both tensor
// containers (tensor_file.hpp; docs/weights-format.md has the full layout).
//
// Weights file, version 1
//   magic   "PFLKDISC"
//   header  [robots N, samples C, channels Ch, hidden H]   (4 × i64)
//   tensors, in this order (PyTorch layout and order; float32 unless noted):
//     conv.weight [Ch, C, 3, 3]     conv.bias [Ch]
//     bn.weight [Ch]                bn.bias [Ch]
//     bn.running_mean [Ch]          bn.running_var [Ch]
//     bn.num_batches_tracked []  int64
//     fc1.weight [H, Ch·N·3]        fc1.bias [H]
//     fc2.weight [N, H]             fc2.bias [N]
//   Readers look tensors up by name; extra tensors are an error, so are
//   missing ones, wrong dtypes and wrong shapes, and so is a float that is not
//   finite (or a negative bn.running_var).
//
// Optimiser state, version 1
//   magic   "PFLKSGD\0"
//   header  [robots N, samples C, channels Ch, hidden H, steps]
//   tensors "momentum.<param>" float32, one per trainable parameter, its shape,
//   every value finite.
#pragma once

#include <string>

#include "coordinator/nn/discriminator_net.hpp"
#include "coordinator/nn/sgd.hpp"
#include "coordinator/files/tensor_file.hpp"

namespace privflock {

inline constexpr std::uint32_t kWeightsVersion = 1;
inline constexpr std::uint32_t kOptimizerStateVersion = 1;

// Serialise / write the network's parameters and BatchNorm buffers. Writing
// throws FileFormatError on I/O errors.
std::string encode_weights(const nn::DiscriminatorNet<float>& net);
void save_weights(const nn::DiscriminatorNet<float>& net, const std::string& path);

// The N, C, Ch, H stored in a weights file (dropout is a training setting and
// is taken from `dropout`). Throws FileFormatError for a bad file.
nn::DiscriminatorShape weights_shape(const TensorFile& file, const std::string& source,
                                     double dropout = 0.5);

// A new network with the file's shape and values. Throws FileFormatError.
nn::DiscriminatorNet<float> decode_weights(std::string_view bytes, const std::string& source,
                                           double dropout = 0.5);
nn::DiscriminatorNet<float> load_weights(const std::string& path, double dropout = 0.5);

// Overwrites `net`'s values. A file whose N, C, Ch or H (or any tensor's shape)
// differs throws FileFormatError naming both shapes; `net` is unchanged then.
void decode_weights_into(nn::DiscriminatorNet<float>& net, std::string_view bytes,
                         const std::string& source);
void load_weights_into(nn::DiscriminatorNet<float>& net, const std::string& path);

// Momentum buffers and step count of `sgd`, which optimises `net`.
std::string encode_optimizer_state(const nn::Sgd<float>& sgd, const nn::DiscriminatorNet<float>& net);
// Restores what encode_optimizer_state wrote into `sgd` (which must optimise a
// network of `net`'s shape). Throws FileFormatError on any mismatch.
void decode_optimizer_state(nn::Sgd<float>& sgd, const nn::DiscriminatorNet<float>& net,
                            std::string_view bytes, const std::string& source);

}  // namespace privflock
