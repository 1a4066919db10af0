#include "coordinator/adversary/weights_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>
#include <set>
#include <stdexcept>

namespace privflock {
namespace {

constexpr std::array<char, 8> kSgdMagic{'P', 'F', 'L', 'K', 'S', 'G', 'D', '\0'};

std::vector<std::int64_t> header_of(const nn::DiscriminatorShape& s) {
  return {s.robots, s.samples, s.channels, s.hidden};
}

std::vector<std::int64_t> header_of(const nn::SetDiscriminatorShape& s) { return {s.robots, s.samples, s.hidden}; }

const nn::DiscriminatorNet<float>& as_cnn(const nn::Network<float>& net) {
  return static_cast<const nn::DiscriminatorNet<float>&>(net);
}
nn::DiscriminatorNet<float>& as_cnn(nn::Network<float>& net) { return static_cast<nn::DiscriminatorNet<float>&>(net); }
const nn::SetDiscriminatorNet<float>& as_set(const nn::Network<float>& net) {
  return static_cast<const nn::SetDiscriminatorNet<float>&>(net);
}

// The weights-file header of `net` (its architecture's).
std::vector<std::int64_t> header_of(const nn::Network<float>& net) {
  if (net.architecture() == DiscriminatorArchitecture::set) return header_of(as_set(net).shape());
  return header_of(as_cnn(net).shape());
}

std::string shape_text(const nn::DiscriminatorShape& s) {
  return "N=" + std::to_string(s.robots) + " C=" + std::to_string(s.samples) +
         " channels=" + std::to_string(s.channels) + " hidden=" + std::to_string(s.hidden);
}

std::string shape_text(const nn::SetDiscriminatorShape& s) {
  return "N=" + std::to_string(s.robots) + " C=" + std::to_string(s.samples) + " hidden=" + std::to_string(s.hidden);
}

std::string architecture_text(DiscriminatorArchitecture a) {
  return std::string("the ") + to_string(a) + " network";
}

const std::array<char, 8>& magic_of(DiscriminatorArchitecture a) {
  return a == DiscriminatorArchitecture::set ? kSetWeightsMagic : kCnnWeightsMagic;
}

void check_version(const TensorFile& f, std::uint32_t supported, const std::string& source) {
  if (f.version != supported)
    throw FileFormatError(source + ": version " + std::to_string(f.version) +
                          " is not supported (this build reads version " + std::to_string(supported) + ")");
}

void check_header_values(const TensorFile& f, std::size_t count, const char* names, const std::string& source) {
  if (f.header.size() != count)
    throw FileFormatError(source + ": header has " + std::to_string(f.header.size()) + " values, expected " +
                          std::to_string(count) + " (" + names + ")");
  for (auto v : f.header)
    if (v < 1 || v > (1 << 20)) throw FileFormatError(source + ": corrupt header value " + std::to_string(v));
}

const Tensor& require(const TensorFile& f, const std::string& name, DType dtype,
                      const std::vector<std::int64_t>& shape, const std::string& source) {
  const Tensor* t = f.find(name);
  if (t == nullptr) throw FileFormatError(source + ": missing tensor '" + name + "'");
  if (t->dtype != dtype)
    throw FileFormatError(source + ": tensor '" + name + "' is " + to_string(t->dtype) + ", expected " +
                          to_string(dtype));
  if (t->shape != shape)
    throw FileFormatError(source + ": tensor '" + name + "' has shape " + shape_string(t->shape) +
                          " in the file but the network expects " + shape_string(shape));
  return *t;
}

// Every value of float tensor `t` is finite (and, for `non_negative`, >= 0);
// else FileFormatError naming the tensor and the first bad index.
void check_values(const Tensor& t, const std::string& source, bool non_negative = false) {
  const std::vector<float> v = t.to_f32();
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (!std::isfinite(v[i]) || (non_negative && v[i] < 0))
      throw FileFormatError(source + ": tensor '" + t.name + "' holds " + std::to_string(v[i]) + " at index " +
                            std::to_string(i) + (non_negative ? "; its values must be finite and >= 0" :
                                                                "; its values must be finite"));
  }
}

void copy_into(const Tensor& t, std::vector<float>& dst) {
  const auto v = t.to_f32();
  std::copy(v.begin(), v.end(), dst.begin());
}

// The float tensors of a weights file with header [N, C, Ch, H] (the layout in
// weights_file.hpp), in 64-bit arithmetic: known before any network exists.
std::vector<std::pair<std::string, std::vector<std::int64_t>>> file_layout(const std::vector<std::int64_t>& h) {
  const std::int64_t n = h[0], c = h[1], ch = h[2], hidden = h[3];
  return {{"conv.weight", {ch, c, 3, 3}}, {"conv.bias", {ch}},         {"bn.weight", {ch}},
          {"bn.bias", {ch}},              {"bn.running_mean", {ch}},   {"bn.running_var", {ch}},
          {"fc1.weight", {hidden, ch * n * 3}}, {"fc1.bias", {hidden}}, {"fc2.weight", {n, hidden}},
          {"fc2.bias", {n}}};
}

// The same for a set-network file with header [N, C, H].
std::vector<std::pair<std::string, std::vector<std::int64_t>>> set_file_layout(const std::vector<std::int64_t>& h) {
  const std::int64_t c = h[1], hidden = h[2];
  return {{"enc1.weight", {hidden, 6 * c}},       {"enc1.bias", {hidden}}, {"enc2.weight", {hidden, hidden}},
          {"enc2.bias", {hidden}},                {"score1.weight", {hidden, 2 * hidden}},
          {"score1.bias", {hidden}},              {"score2.weight", {1, hidden}}, {"score2.bias", {1}}};
}

// The network counts a window's values and a layer's inputs in int: a header
// whose products do not fit is corrupt (checked in 64-bit arithmetic).
void check_fits_int(std::initializer_list<std::int64_t> products, const TensorFile& f, const std::string& source) {
  constexpr std::int64_t kIntMax = std::numeric_limits<int>::max();
  for (std::int64_t p : products)
    if (p > kIntMax)
      throw FileFormatError(source + ": corrupt header " + shape_string(f.header) + " (a network too large to hold)");
}

std::vector<std::int64_t> bn_shape(const nn::DiscriminatorNet<float>& net) {
  return {net.shape().channels};
}

// Every tensor of `f` is in `expected`, once.
void check_no_extra(const TensorFile& f, const std::set<std::string>& expected, const std::string& source) {
  for (const auto& t : f.tensors)
    if (!expected.count(t.name)) throw FileFormatError(source + ": unexpected tensor '" + t.name + "'");
  if (f.tensors.size() != expected.size())
    throw FileFormatError(source + ": duplicate tensors (" + std::to_string(f.tensors.size()) + " records)");
}

std::string encode_cnn(const nn::DiscriminatorNet<float>& net) {
  TensorFile f;
  f.magic = kCnnWeightsMagic;
  f.version = kWeightsVersion;
  f.header = header_of(net.shape());
  const auto params = net.parameters();
  auto add_param = [&](const nn::Param<float>& p) {
    f.tensors.push_back(Tensor::from_f32(p.name, p.shape, p.value.data()));
  };
  add_param(*params[0]);
  add_param(*params[1]);
  add_param(*params[2]);
  add_param(*params[3]);
  const auto& bn = net.batchnorm();
  f.tensors.push_back(Tensor::from_f32("bn.running_mean", bn_shape(net), bn.running_mean().data()));
  f.tensors.push_back(Tensor::from_f32("bn.running_var", bn_shape(net), bn.running_var().data()));
  const std::int64_t tracked = bn.num_batches_tracked();
  f.tensors.push_back(Tensor::from_i64("bn.num_batches_tracked", {}, &tracked));
  for (int i = 4; i < 8; ++i) add_param(*params[i]);
  return encode_tensor_file(f);
}

std::string encode_set(const nn::SetDiscriminatorNet<float>& net) {
  TensorFile f;
  f.magic = kSetWeightsMagic;
  f.version = kSetWeightsVersion;
  f.header = header_of(net.shape());
  for (const auto* p : net.parameters()) f.tensors.push_back(Tensor::from_f32(p->name, p->shape, p->value.data()));
  return encode_tensor_file(f);
}

void decode_cnn_into(nn::DiscriminatorNet<float>& net, const TensorFile& f, const std::string& source) {
  nn::DiscriminatorShape file_shape = weights_shape(f, source, net.shape().dropout);
  if (!(file_shape == net.shape()))
    throw FileFormatError(source + ": weights are for " + shape_text(file_shape) +
                          " but the network is " + shape_text(net.shape()));
  // Validate everything before touching the network.
  std::set<std::string> expected;
  std::vector<const Tensor*> found;
  for (const auto* p : net.parameters()) {
    found.push_back(&require(f, p->name, DType::f32, p->shape, source));
    expected.insert(p->name);
  }
  const Tensor& rm = require(f, "bn.running_mean", DType::f32, bn_shape(net), source);
  const Tensor& rv = require(f, "bn.running_var", DType::f32, bn_shape(net), source);
  const Tensor& nbt = require(f, "bn.num_batches_tracked", DType::i64, {}, source);
  expected.insert({"bn.running_mean", "bn.running_var", "bn.num_batches_tracked"});
  check_no_extra(f, expected, source);
  for (const Tensor* t : found) check_values(*t, source);
  check_values(rm, source);
  check_values(rv, source, true);
  auto params = net.parameters();
  for (std::size_t i = 0; i < params.size(); ++i) copy_into(*found[i], params[i]->value);
  copy_into(rm, net.batchnorm().running_mean());
  copy_into(rv, net.batchnorm().running_var());
  net.batchnorm().num_batches_tracked() = nbt.to_i64().at(0);
}

void decode_set_into(nn::SetDiscriminatorNet<float>& net, const TensorFile& f, const std::string& source) {
  const nn::SetDiscriminatorShape file_shape = set_weights_shape(f, source, net.shape().dropout);
  if (!(file_shape == net.shape()))
    throw FileFormatError(source + ": weights are for " + shape_text(file_shape) + " but the network is " +
                          shape_text(net.shape()));
  std::set<std::string> expected;
  std::vector<const Tensor*> found;
  for (const auto* p : net.parameters()) {
    found.push_back(&require(f, p->name, DType::f32, p->shape, source));
    expected.insert(p->name);
  }
  check_no_extra(f, expected, source);
  for (const Tensor* t : found) check_values(*t, source);
  auto params = net.parameters();
  for (std::size_t i = 0; i < params.size(); ++i) copy_into(*found[i], params[i]->value);
}

}  // namespace

DiscriminatorArchitecture weights_architecture(std::string_view bytes, const std::string& source) {
  if (bytes.size() >= 8) {
    if (std::memcmp(bytes.data(), kCnnWeightsMagic.data(), 8) == 0) return DiscriminatorArchitecture::cnn;
    if (std::memcmp(bytes.data(), kSetWeightsMagic.data(), 8) == 0) return DiscriminatorArchitecture::set;
  }
  // The container's own message ("truncated …", "not a 'PFLKDISC' file").
  decode_tensor_file(bytes, kCnnWeightsMagic, source);
  throw FileFormatError(source + ": not a discriminator weights file");
}

std::string encode_weights(const nn::Network<float>& net) {
  if (net.architecture() == DiscriminatorArchitecture::set) return encode_set(as_set(net));
  return encode_cnn(as_cnn(net));
}

void save_weights(const nn::Network<float>& net, const std::string& path) {
  write_file_bytes(path, encode_weights(net));
}

nn::DiscriminatorShape weights_shape(const TensorFile& f, const std::string& source, double dropout) {
  check_version(f, kWeightsVersion, source);
  check_header_values(f, 4, "N, C, channels, hidden", source);
  check_fits_int({f.header[1] * f.header[0] * 3, f.header[2] * f.header[0] * 3}, f, source);
  nn::DiscriminatorShape s;
  s.robots = static_cast<int>(f.header[0]);
  s.samples = static_cast<int>(f.header[1]);
  s.channels = static_cast<int>(f.header[2]);
  s.hidden = static_cast<int>(f.header[3]);
  s.dropout = dropout;
  return s;
}

nn::SetDiscriminatorShape set_weights_shape(const TensorFile& f, const std::string& source, double dropout) {
  check_version(f, kSetWeightsVersion, source);
  check_header_values(f, 3, "N, C, hidden", source);
  check_fits_int({f.header[1] * f.header[0] * 3, 6 * f.header[1] * f.header[2], 2 * f.header[2] * f.header[2]}, f,
                 source);
  nn::SetDiscriminatorShape s;
  s.robots = static_cast<int>(f.header[0]);
  s.samples = static_cast<int>(f.header[1]);
  s.hidden = static_cast<int>(f.header[2]);
  s.dropout = dropout;
  return s;
}

void decode_weights_into(nn::Network<float>& net, std::string_view bytes, const std::string& source) {
  const DiscriminatorArchitecture file_arch = weights_architecture(bytes, source);
  if (file_arch != net.architecture())
    throw FileFormatError(source + ": weights are for " + architecture_text(file_arch) + " but the network is " +
                          architecture_text(net.architecture()));
  const TensorFile f = decode_tensor_file(bytes, magic_of(file_arch), source);
  if (file_arch == DiscriminatorArchitecture::set)
    decode_set_into(static_cast<nn::SetDiscriminatorNet<float>&>(net), f, source);
  else
    decode_cnn_into(as_cnn(net), f, source);
}

nn::DiscriminatorNet<float> decode_weights(std::string_view bytes, const std::string& source, double dropout) {
  const DiscriminatorArchitecture arch = weights_architecture(bytes, source);
  if (arch != DiscriminatorArchitecture::cnn)
    throw FileFormatError(source + ": weights are for " + architecture_text(arch) + ", not the cnn network");
  const TensorFile f = decode_tensor_file(bytes, kCnnWeightsMagic, source);
  const nn::DiscriminatorShape shape = weights_shape(f, source, dropout);
  // The file must hold the tensors its header promises before a network of
  // that shape is made, so a hostile header cannot make one larger than the file.
  for (const auto& [name, dims] : file_layout(f.header)) require(f, name, DType::f32, dims, source);
  nn::DiscriminatorNet<float> net(shape);
  decode_cnn_into(net, f, source);
  return net;
}

nn::DiscriminatorNet<float> load_weights(const std::string& path, double dropout) {
  return decode_weights(read_file_bytes(path), path, dropout);
}

std::unique_ptr<nn::Network<float>> decode_any_weights(std::string_view bytes, const std::string& source,
                                                       double dropout) {
  const DiscriminatorArchitecture arch = weights_architecture(bytes, source);
  if (arch == DiscriminatorArchitecture::cnn)
    return std::make_unique<nn::DiscriminatorNet<float>>(decode_weights(bytes, source, dropout));
  const TensorFile f = decode_tensor_file(bytes, kSetWeightsMagic, source);
  const nn::SetDiscriminatorShape shape = set_weights_shape(f, source, dropout);
  for (const auto& [name, dims] : set_file_layout(f.header)) require(f, name, DType::f32, dims, source);
  auto net = std::make_unique<nn::SetDiscriminatorNet<float>>(shape);
  decode_set_into(*net, f, source);
  return net;
}

std::unique_ptr<nn::Network<float>> load_any_weights(const std::string& path, double dropout) {
  return decode_any_weights(read_file_bytes(path), path, dropout);
}

void load_weights_into(nn::Network<float>& net, const std::string& path) {
  decode_weights_into(net, read_file_bytes(path), path);
}

std::string encode_optimizer_state(const nn::Sgd<float>& sgd, const nn::Network<float>& net) {
  TensorFile f;
  f.magic = kSgdMagic;
  f.version = kOptimizerStateVersion;
  f.header = header_of(net);
  f.header.push_back(sgd.steps());
  const auto params = net.parameter_list();
  const auto& bufs = sgd.momentum_buffers();
  if (bufs.size() != params.size())
    throw FileFormatError("encode_optimizer_state: optimiser has " + std::to_string(bufs.size()) +
                          " buffers, network " + std::to_string(params.size()) + " parameters");
  for (std::size_t i = 0; i < params.size(); ++i) {
    if (bufs[i].size() != params[i]->size())
      throw FileFormatError("encode_optimizer_state: buffer size mismatch for " + params[i]->name);
    f.tensors.push_back(Tensor::from_f32("momentum." + params[i]->name, params[i]->shape, bufs[i].data()));
  }
  return encode_tensor_file(f);
}

void decode_optimizer_state(nn::Sgd<float>& sgd, const nn::Network<float>& net, std::string_view bytes,
                            const std::string& source) {
  const TensorFile f = decode_tensor_file(bytes, kSgdMagic, source);
  check_version(f, kOptimizerStateVersion, source);
  auto want = header_of(net);
  if (f.header.size() != want.size() + 1 || !std::equal(want.begin(), want.end(), f.header.begin()))
    throw FileFormatError(source + ": optimiser state header " + shape_string(f.header) +
                          " does not match the network " + shape_string(want) + " + [steps]");
  const auto params = net.parameter_list();
  if (f.tensors.size() != params.size())
    throw FileFormatError(source + ": " + std::to_string(f.tensors.size()) + " momentum tensors, expected " +
                          std::to_string(params.size()));
  std::vector<std::vector<float>> bufs;
  for (const auto* p : params) {
    const Tensor& t = require(f, "momentum." + p->name, DType::f32, p->shape, source);
    check_values(t, source);
    bufs.push_back(t.to_f32());
  }
  try {
    sgd.set_state(std::move(bufs), f.header.back());
  } catch (const std::invalid_argument& e) {
    throw FileFormatError(source + ": " + e.what());
  }
}

}  // namespace privflock
