#include "coordinator/files/tensor_file.hpp"

#include "common/atomic_file.hpp"

#include <algorithm>
#include <bit>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

namespace privflock {

static_assert(std::endian::native == std::endian::little,
              "tensor files are little-endian; this build assumes a little-endian host");

const char* to_string(DType d) {
  switch (d) {
    case DType::f32: return "float32";
    case DType::i32: return "int32";
    case DType::i64: return "int64";
  }
  return "unknown";
}

std::size_t dtype_size(DType d) { return d == DType::i64 ? 8 : 4; }

std::string shape_string(const std::vector<std::int64_t>& shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  return s + "]";
}

std::int64_t Tensor::elements() const {
  std::int64_t n = 1;
  for (auto d : shape) n *= d;
  return n;
}

namespace {

template <class V>
Tensor make_tensor(std::string name, DType dtype, std::vector<std::int64_t> shape, const V* data) {
  Tensor t;
  t.name = std::move(name);
  t.dtype = dtype;
  t.shape = std::move(shape);
  const auto n = static_cast<std::size_t>(t.elements());
  t.bytes.assign(reinterpret_cast<const char*>(data), n * sizeof(V));
  return t;
}

template <class V>
std::vector<V> tensor_values(const Tensor& t, DType want) {
  if (t.dtype != want)
    throw FileFormatError("tensor '" + t.name + "' is " + to_string(t.dtype) + ", expected " +
                          to_string(want));
  std::vector<V> out(t.bytes.size() / sizeof(V));
  if (!out.empty()) std::memcpy(out.data(), t.bytes.data(), out.size() * sizeof(V));
  return out;
}

std::string printable_magic(std::string_view m) {
  std::string s;
  for (unsigned char c : m) {
    if (c >= 32 && c < 127) {
      s += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      s += buf;
    }
  }
  return s;
}

}  // namespace

Tensor Tensor::from_f32(std::string name, std::vector<std::int64_t> shape, const float* data) {
  return make_tensor(std::move(name), DType::f32, std::move(shape), data);
}
Tensor Tensor::from_i32(std::string name, std::vector<std::int64_t> shape, const std::int32_t* data) {
  return make_tensor(std::move(name), DType::i32, std::move(shape), data);
}
Tensor Tensor::from_i64(std::string name, std::vector<std::int64_t> shape, const std::int64_t* data) {
  return make_tensor(std::move(name), DType::i64, std::move(shape), data);
}
std::vector<float> Tensor::to_f32() const { return tensor_values<float>(*this, DType::f32); }
std::vector<std::int32_t> Tensor::to_i32() const { return tensor_values<std::int32_t>(*this, DType::i32); }
std::vector<std::int64_t> Tensor::to_i64() const { return tensor_values<std::int64_t>(*this, DType::i64); }

const Tensor* TensorFile::find(std::string_view name) const {
  for (const auto& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

std::uint32_t crc32(std::string_view bytes, std::uint32_t crc) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (unsigned char b : bytes) crc = table[(crc ^ b) & 0xFFu] ^ (crc >> 8);
  return ~crc;
}

std::string encode_tensor_file(const TensorFile& file) {
  ByteWriter w;
  w.raw(std::string_view(file.magic.data(), 8));
  w.u32(file.version);
  w.u32(static_cast<std::uint32_t>(file.header.size()));
  for (auto v : file.header) w.i64(v);
  w.u32(static_cast<std::uint32_t>(file.tensors.size()));
  for (const auto& t : file.tensors) {
    if (t.name.empty() || t.name.size() > 255)
      throw FileFormatError("tensor name must be 1..255 bytes, got '" + t.name + "'");
    if (t.shape.size() > 8) throw FileFormatError("tensor '" + t.name + "' has rank > 8");
    if (static_cast<std::size_t>(t.elements()) * dtype_size(t.dtype) != t.bytes.size())
      throw FileFormatError("tensor '" + t.name + "' payload does not match its shape");
    w.u16(static_cast<std::uint16_t>(t.name.size()));
    w.raw(t.name);
    w.u8(static_cast<std::uint8_t>(t.dtype));
    w.u8(static_cast<std::uint8_t>(t.shape.size()));
    for (auto d : t.shape) w.i64(d);
    w.sized(t.bytes);
  }
  w.u32(crc32(w.bytes()));
  return w.take();
}

TensorFile decode_tensor_file(std::string_view bytes, const std::array<char, 8>& expected_magic,
                              const std::string& source) {
  const std::string_view want(expected_magic.data(), 8);
  if (bytes.size() < 8 || bytes.substr(0, 8) != want)
    throw FileFormatError(source + ": not a '" + printable_magic(want) + "' file (starts with '" +
                          printable_magic(bytes.substr(0, std::min<std::size_t>(8, bytes.size()))) +
                          "')");
  if (bytes.size() < 8 + 4 + 4 + 4 + 4)
    throw FileFormatError(source + ": truncated: " + std::to_string(bytes.size()) + " bytes");
  // The CRC is the last 4 bytes; the body is everything before it.
  const std::string_view body = bytes.substr(0, bytes.size() - 4);
  ByteReader r(body, source);
  TensorFile f;
  std::memcpy(f.magic.data(), bytes.data(), 8);
  r.skip(8, "magic");
  f.version = r.u32("version");
  const auto m = r.u32("header count");
  if (m > 1024) throw FileFormatError(source + ": corrupt: header count " + std::to_string(m));
  for (std::uint32_t i = 0; i < m; ++i) f.header.push_back(r.i64("header value"));
  const auto count = r.u32("tensor count");
  if (count > 100000) throw FileFormatError(source + ": corrupt: tensor count " + std::to_string(count));
  for (std::uint32_t i = 0; i < count; ++i) {
    Tensor t;
    const auto len = r.u16("tensor name length");
    if (len == 0 || len > 255)
      throw FileFormatError(source + ": corrupt: tensor name length " + std::to_string(len));
    t.name = std::string(r.raw(len, "tensor name"));
    const auto dt = r.u8("dtype");
    if (dt < 1 || dt > 3)
      throw FileFormatError(source + ": corrupt: tensor '" + t.name + "' has dtype code " + std::to_string(dt));
    t.dtype = static_cast<DType>(dt);
    const auto rank = r.u8("rank");
    if (rank > 8) throw FileFormatError(source + ": corrupt: tensor '" + t.name + "' has rank " + std::to_string(rank));
    // At most 2^40 elements; checked before each product, which must not wrap.
    constexpr std::uint64_t kMaxElements = std::uint64_t{1} << 40;
    std::uint64_t elements = 1;
    for (int k = 0; k < rank; ++k) {
      const auto d = r.i64("dimension");
      if (d < 0 || d > static_cast<std::int64_t>(kMaxElements))
        throw FileFormatError(source + ": corrupt: tensor '" + t.name + "' has dimension " + std::to_string(d));
      t.shape.push_back(d);
      const auto ud = static_cast<std::uint64_t>(d);
      if (ud != 0 && elements > kMaxElements / ud)
        throw FileFormatError(source + ": corrupt: tensor '" + t.name + "' is too large");
      elements *= ud;
    }
    const auto size = r.u64("payload size");
    if (size != elements * dtype_size(t.dtype))
      throw FileFormatError(source + ": corrupt: tensor '" + t.name + "' " + shape_string(t.shape) + " " +
                            to_string(t.dtype) + " declares " + std::to_string(size) + " payload bytes");
    t.bytes = std::string(r.raw(size, "payload of tensor '" + t.name + "'"));
    f.tensors.push_back(std::move(t));
  }
  if (r.left() != 0)
    throw FileFormatError(source + ": corrupt: " + std::to_string(r.left()) + " unexpected bytes before the CRC");
  std::uint32_t stored;
  std::memcpy(&stored, bytes.data() + body.size(), 4);
  const std::uint32_t computed = crc32(body);
  if (stored != computed) {
    char buf[96];
    std::snprintf(buf, sizeof buf, ": corrupt: CRC mismatch (stored %08x, computed %08x)", stored, computed);
    throw FileFormatError(source + buf);
  }
  return f;
}

std::string read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileFormatError(path + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw FileFormatError(path + ": read error");
  return std::move(ss).str();
}

void write_file_bytes(const std::string& path, std::string_view bytes) {
  try {
    write_file_atomic(path, bytes);
  } catch (const std::runtime_error& e) {
    throw FileFormatError(e.what());
  }
}

}  // namespace privflock
