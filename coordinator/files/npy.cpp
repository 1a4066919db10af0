#include "coordinator/files/npy.hpp"

#include <cctype>
#include <cstring>
#include <stdexcept>

namespace privflock {
namespace {

constexpr std::string_view kMagic("\x93NUMPY", 6);

template <class V>
std::string encode(const std::vector<std::int64_t>& shape, const std::vector<V>& data, const char* descr) {
  std::int64_t n = 1;
  for (auto d : shape) {
    if (d < 0) throw std::invalid_argument("encode_npy: negative dimension");
    n *= d;
  }
  if (static_cast<std::size_t>(n) != data.size())
    throw std::invalid_argument("encode_npy: shape " + shape_string(shape) + " holds " + std::to_string(n) +
                                " values, data has " + std::to_string(data.size()));
  std::string dict = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    dict += std::to_string(shape[i]);
    if (shape.size() == 1 || i + 1 < shape.size()) dict += ",";
    if (i + 1 < shape.size()) dict += " ";
  }
  dict += "), }";
  // Pad with spaces so that magic + version + length + header is a multiple of 64, ending in '\n'.
  const std::size_t prefix = kMagic.size() + 2 + 2;
  std::size_t total = prefix + dict.size() + 1;
  dict.append((64 - total % 64) % 64, ' ');
  dict += '\n';
  ByteWriter out;
  out.raw(kMagic);
  out.u8(1);  // format version 1.0
  out.u8(0);
  out.u16(static_cast<std::uint16_t>(dict.size()));
  out.raw(dict);
  out.raw(std::string_view(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(V)));
  return out.take();
}

// Value of `key` in the header dict, as raw text up to the matching end.
std::string dict_value(const std::string& header, const std::string& key, const std::string& source) {
  const std::string quoted1 = "'" + key + "'", quoted2 = "\"" + key + "\"";
  auto pos = header.find(quoted1);
  std::size_t klen = quoted1.size();
  if (pos == std::string::npos) {
    pos = header.find(quoted2);
    klen = quoted2.size();
  }
  if (pos == std::string::npos) throw FileFormatError(source + ": .npy header has no '" + key + "': " + header);
  pos = header.find(':', pos + klen);
  if (pos == std::string::npos) throw FileFormatError(source + ": malformed .npy header: " + header);
  ++pos;
  while (pos < header.size() && std::isspace(static_cast<unsigned char>(header[pos]))) ++pos;
  if (pos >= header.size()) throw FileFormatError(source + ": malformed .npy header: " + header);
  std::size_t end;
  if (header[pos] == '(') {
    end = header.find(')', pos);
    if (end == std::string::npos) throw FileFormatError(source + ": malformed .npy shape: " + header);
    ++end;
  } else if (header[pos] == '\'' || header[pos] == '"') {
    end = header.find(header[pos], pos + 1);
    if (end == std::string::npos) throw FileFormatError(source + ": malformed .npy header: " + header);
    ++end;
  } else {
    end = header.find_first_of(",}", pos);
    if (end == std::string::npos) end = header.size();
  }
  std::string v = header.substr(pos, end - pos);
  while (!v.empty() && std::isspace(static_cast<unsigned char>(v.back()))) v.pop_back();
  return v;
}

std::vector<std::int64_t> parse_shape(const std::string& text, const std::string& source) {
  // "(a, b, c)" or "(a,)" or "()"
  std::vector<std::int64_t> shape;
  std::size_t i = 1;
  while (i < text.size()) {
    while (i < text.size() && (std::isspace(static_cast<unsigned char>(text[i])) || text[i] == ',')) ++i;
    if (i >= text.size() || text[i] == ')') break;
    if (!std::isdigit(static_cast<unsigned char>(text[i])))
      throw FileFormatError(source + ": malformed .npy shape " + text);
    std::int64_t v = 0;
    while (i < text.size() && std::isdigit(static_cast<unsigned char>(text[i]))) {
      v = v * 10 + (text[i] - '0');
      if (v > (std::int64_t{1} << 40)) throw FileFormatError(source + ": .npy dimension too large in " + text);
      ++i;
    }
    shape.push_back(v);
  }
  return shape;
}

template <class V>
NpyArray<V> decode(std::string_view bytes, const std::string& source, const char* want_descr,
                   const char* type_name) {
  if (bytes.size() < 10 || bytes.substr(0, 6) != kMagic)
    throw FileFormatError(source + ": not a .npy file (bad magic)");
  ByteReader r(bytes, source);
  r.skip(kMagic.size(), ".npy magic");
  const int major = r.u8(".npy format version");
  r.u8(".npy format version");
  std::size_t header_len = 0;
  if (major == 1) {
    header_len = r.u16(".npy header length");
  } else if (major == 2 || major == 3) {
    header_len = r.u32(".npy header length");
  } else {
    throw FileFormatError(source + ": unsupported .npy format version " + std::to_string(major));
  }
  const std::string header(r.raw(header_len, ".npy header"));
  const std::size_t offset = r.pos();
  const std::string descr = dict_value(header, "descr", source);
  const std::string fortran = dict_value(header, "fortran_order", source);
  const std::string shape_text = dict_value(header, "shape", source);
  if (fortran != "False")
    throw FileFormatError(source + ": fortran_order arrays are not supported (save with np.ascontiguousarray)");
  const std::string want = std::string("'") + want_descr + "'";
  if (descr != want && descr != std::string("\"") + want_descr + "\"")
    throw FileFormatError(source + ": dtype " + descr + ", expected " + want + " (" + type_name +
                          "; convert with .astype(np." + type_name + "))");
  NpyArray<V> a;
  a.shape = parse_shape(shape_text, source);
  // At most 2^40 values; checked before each product, which must not wrap.
  constexpr std::uint64_t kMaxValues = std::uint64_t{1} << 40;
  std::uint64_t n = 1;
  for (auto d : a.shape) {
    const auto ud = static_cast<std::uint64_t>(d);
    if (ud != 0 && n > kMaxValues / ud)
      throw FileFormatError(source + ": .npy shape " + shape_string(a.shape) + " holds too many values");
    n *= ud;
  }
  const std::size_t payload = r.left();
  if (payload != n * sizeof(V))
    throw FileFormatError(source + ": .npy payload is " + std::to_string(payload) + " bytes but shape " +
                          shape_string(a.shape) + " needs " + std::to_string(n * sizeof(V)) +
                          (payload < n * sizeof(V) ? " (truncated)" : " (trailing data)"));
  a.data.resize(n);
  if (n) std::memcpy(a.data.data(), bytes.data() + offset, n * sizeof(V));
  return a;
}

}  // namespace

std::string encode_npy(const std::vector<std::int64_t>& shape, const std::vector<float>& data) {
  return encode(shape, data, "<f4");
}
std::string encode_npy(const std::vector<std::int64_t>& shape, const std::vector<std::int32_t>& data) {
  return encode(shape, data, "<i4");
}
void write_npy(const std::string& path, const std::vector<std::int64_t>& shape, const std::vector<float>& data) {
  write_file_bytes(path, encode_npy(shape, data));
}
void write_npy(const std::string& path, const std::vector<std::int64_t>& shape,
               const std::vector<std::int32_t>& data) {
  write_file_bytes(path, encode_npy(shape, data));
}
NpyArray<float> decode_npy_f32(std::string_view bytes, const std::string& source) {
  return decode<float>(bytes, source, "<f4", "float32");
}
NpyArray<std::int32_t> decode_npy_i32(std::string_view bytes, const std::string& source) {
  return decode<std::int32_t>(bytes, source, "<i4", "int32");
}
NpyArray<float> read_npy_f32(const std::string& path) { return decode_npy_f32(read_file_bytes(path), path); }
NpyArray<std::int32_t> read_npy_i32(const std::string& path) {
  return decode_npy_i32(read_file_bytes(path), path);
}

}  // namespace privflock
