// The discriminator's weights files and optimiser-state file, all tensor
// containers (tensor_file.hpp; docs/weights-format.md has the full layout).
// The magic names the architecture, so a CNN file of any age still loads.
//
// CNN weights file, version 1
//   magic   "PFLKDISC"
//   header  [robots N, samples C, channels Ch, hidden H]   (4 × i64)
//   tensors, in this order (PyTorch layout and order; float32 unless noted):
//     conv.weight [Ch, C, 3, 3]     conv.bias [Ch]
//     bn.weight [Ch]                bn.bias [Ch]
//     bn.running_mean [Ch]          bn.running_var [Ch]
//     bn.num_batches_tracked []  int64
//     fc1.weight [H, Ch·N·3]        fc1.bias [H]
//     fc2.weight [N, H]             fc2.bias [N]
//
// Set-network weights file, version 1
//   magic   "PFLKDSET"
//   header  [robots N, samples C, hidden H]   (3 × i64)
//   tensors (float32, in this order):
//     enc1.weight [H, 6C]     enc1.bias [H]
//     enc2.weight [H, H]      enc2.bias [H]
//     score1.weight [H, 2H]   score1.bias [H]
//     score2.weight [1, H]    score2.bias [1]
//
//   Readers look tensors up by name; extra tensors are an error, so are
//   missing ones, wrong dtypes and wrong shapes, and so is a float that is not
//   finite (or a negative bn.running_var).
//
// Optimiser state, version 1
//   magic   "PFLKSGD\0"
//   header  the network's weights-file header, then steps
//   tensors "momentum.<param>" float32, one per trainable parameter, its shape,
//   every value finite.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "common/config.hpp"
#include "coordinator/nn/discriminator_net.hpp"
#include "coordinator/nn/network.hpp"
#include "coordinator/nn/set_discriminator.hpp"
#include "coordinator/nn/sgd.hpp"
#include "coordinator/files/tensor_file.hpp"

namespace privflock {

inline constexpr std::uint32_t kWeightsVersion = 1;
inline constexpr std::uint32_t kSetWeightsVersion = 1;
inline constexpr std::uint32_t kOptimizerStateVersion = 1;
inline constexpr std::array<char, 8> kCnnWeightsMagic{'P', 'F', 'L', 'K', 'D', 'I', 'S', 'C'};
inline constexpr std::array<char, 8> kSetWeightsMagic{'P', 'F', 'L', 'K', 'D', 'S', 'E', 'T'};

// The architecture whose weights `bytes` hold, from the magic. Throws
// FileFormatError (naming `source`) for bytes that are no weights file.
DiscriminatorArchitecture weights_architecture(std::string_view bytes, const std::string& source);

// Serialise / write the network's parameters (and the CNN's BatchNorm
// buffers) in its architecture's format. Writing throws FileFormatError on
// I/O errors.
std::string encode_weights(const nn::Network<float>& net);
void save_weights(const nn::Network<float>& net, const std::string& path);

// The N, C, Ch, H stored in a CNN weights file (dropout is a training setting
// and is taken from `dropout`). Throws FileFormatError for a bad file.
nn::DiscriminatorShape weights_shape(const TensorFile& file, const std::string& source,
                                     double dropout = 0.5);
// The N, C, H stored in a set-network weights file.
nn::SetDiscriminatorShape set_weights_shape(const TensorFile& file, const std::string& source,
                                            double dropout = 0.5);

// A new CNN with the file's shape and values. Throws FileFormatError (also
// for a set-network file).
nn::DiscriminatorNet<float> decode_weights(std::string_view bytes, const std::string& source,
                                           double dropout = 0.5);
nn::DiscriminatorNet<float> load_weights(const std::string& path, double dropout = 0.5);
// A new network of the file's architecture, shape and values.
std::unique_ptr<nn::Network<float>> decode_any_weights(std::string_view bytes, const std::string& source,
                                                       double dropout = 0.5);
std::unique_ptr<nn::Network<float>> load_any_weights(const std::string& path, double dropout = 0.5);

// Overwrites `net`'s values. A file of another architecture, or whose shape
// (or any tensor's shape) differs, throws FileFormatError naming both; `net`
// is unchanged then.
void decode_weights_into(nn::Network<float>& net, std::string_view bytes, const std::string& source);
void load_weights_into(nn::Network<float>& net, const std::string& path);

// Momentum buffers and step count of `sgd`, which optimises `net`.
std::string encode_optimizer_state(const nn::Sgd<float>& sgd, const nn::Network<float>& net);
// Restores what encode_optimizer_state wrote into `sgd` (which must optimise a
// network of `net`'s architecture and shape). Throws FileFormatError on any mismatch.
void decode_optimizer_state(nn::Sgd<float>& sgd, const nn::Network<float>& net, std::string_view bytes,
                            const std::string& source);

}  // namespace privflock
