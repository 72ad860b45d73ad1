// .npy reading and writing.
#include "core/io/npy.h"

#include <cstring>
#include <fstream>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/io/half.h"
#include "core/util/check.h"

namespace g2p {
namespace {

constexpr char kMagic[] = "\x93NUMPY";

struct Header {
  std::string dtype;
  bool fortran = false;
  Shape shape;
  size_t data_offset = 0;
};

std::string ShapeTuple(const Shape& s) {
  std::string out = "(";
  for (size_t i = 0; i < s.size(); ++i) out += std::to_string(s[i]) + (s.size() == 1 || i + 1 < s.size() ? "," : "");
  return out + ")";
}

// The value of 'key' in the header's Python dict literal, as its raw text: a tuple with its
// parentheses, a quoted string without its quotes, or anything else up to the next ',' or '}'.
std::string DictValue(const std::string& dict, const std::string& key, const std::string& path) {
  const auto bad = [&](const std::string& what) -> std::string {
    G2P_FAIL(path, ": .npy header's '", key, "' ", what, ": ", dict);
  };
  const size_t k = dict.find("'" + key + "'");
  if (k == std::string::npos) G2P_FAIL(path, ": .npy header has no '", key, "': ", dict);
  const size_t colon = dict.find(':', k + key.size() + 2);
  if (colon == std::string::npos) return bad("has no value");
  size_t v = colon + 1;
  while (v < dict.size() && dict[v] == ' ') ++v;
  if (v >= dict.size()) return bad("has no value");
  const auto until = [&](size_t end, size_t from, size_t extra) {
    return end == std::string::npos ? bad("is not terminated") : dict.substr(from, end - from + extra);
  };
  if (dict[v] == '(') return until(dict.find(')', v), v, 1);
  if (dict[v] == '\'') return until(dict.find('\'', v + 1), v + 1, 0);
  return until(dict.find_first_of(",}", v), v, 0);
}

// A shape tuple "(3, 4)", "(5,)" or "()": its sizes, each a non-negative integer.
Shape ParseShape(const std::string& tuple, const std::string& path) {
  if (tuple.size() < 2 || tuple.front() != '(' || tuple.back() != ')')
    G2P_FAIL(path, ": .npy header's 'shape' is not a tuple: ", tuple);
  Shape shape;
  std::stringstream ss(tuple.substr(1, tuple.size() - 2));
  std::string item;
  while (std::getline(ss, item, ',')) {
    const size_t a = item.find_first_not_of(' '), b = item.find_last_not_of(' ');
    if (a == std::string::npos) continue;  // the empty item after a trailing comma
    const std::string digits = item.substr(a, b - a + 1);
    if (digits.size() > 18 || digits.find_first_not_of("0123456789") != std::string::npos)
      G2P_FAIL(path, ": .npy header's 'shape' holds '", digits, "', expected non-negative integers: ", tuple);
    shape.push_back(std::stoll(digits));
  }
  return shape;
}

Header ReadHeader(std::istream& in, const std::string& path) {
  char magic[6];
  if (!in.read(magic, 6) || std::memcmp(magic, kMagic, 6) != 0)
    G2P_FAIL(path, ": not a .npy file (no \\x93NUMPY magic)");
  unsigned char version[2] = {0, 0}, b[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(version), 2);
  uint32_t len = 0;
  if (!in) {
    G2P_FAIL(path, ": truncated .npy header");
  } else if (version[0] == 1) {
    if (!in.read(reinterpret_cast<char*>(b), 2)) G2P_FAIL(path, ": truncated .npy header");
    len = b[0] | (b[1] << 8);
  } else if (version[0] == 2 || version[0] == 3) {
    if (!in.read(reinterpret_cast<char*>(b), 4)) G2P_FAIL(path, ": truncated .npy header");
    len = b[0] | (b[1] << 8) | (b[2] << 16) | (static_cast<uint32_t>(b[3]) << 24);
    if (len > (64u << 20)) G2P_FAIL(path, ": .npy header length ", len, " is implausible (over 64 MiB)");
  } else {
    G2P_FAIL(path, ": .npy format version ", int(version[0]), " is not supported (1, 2 or 3 expected)");
  }
  std::string dict(len, '\0');
  if (!in.read(dict.data(), len)) G2P_FAIL(path, ": truncated .npy header");
  Header h;
  h.dtype = DictValue(dict, "descr", path);
  h.fortran = DictValue(dict, "fortran_order", path) == "True";
  h.shape = ParseShape(DictValue(dict, "shape", path), path);
  h.data_offset = static_cast<size_t>(in.tellg());
  return h;
}

}  // namespace

void SaveNpy(const std::string& path, const Tensor& t, StorageType storage) {
  const Tensor c = t.Contiguous();
  const bool half = storage == StorageType::kF16;
  std::string dict = std::string("{'descr': '") + (half ? "<f2" : "<f4") +
                     "', 'fortran_order': False, 'shape': " + ShapeTuple(c.shape()) + ", }";
  // Pad so the data starts on a 64-byte boundary, the header ending in '\n' (NumPy's layout).
  const size_t unpadded = 10 + dict.size() + 1;
  dict += std::string((64 - unpadded % 64) % 64, ' ') + "\n";
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    out.write(kMagic, 6);
    const char version[2] = {1, 0};
    out.write(version, 2);
    const uint16_t len = static_cast<uint16_t>(dict.size());
    const char lb[2] = {static_cast<char>(len & 0xff), static_cast<char>(len >> 8)};
    out.write(lb, 2);
    out.write(dict.data(), static_cast<std::streamsize>(dict.size()));
    if (half) {
      std::vector<uint16_t> h(c.numel());
      for (int64_t i = 0; i < c.numel(); ++i) h[i] = FloatToHalf(c.data()[i]);
      out.write(reinterpret_cast<const char*>(h.data()), static_cast<std::streamsize>(h.size() * 2));
    } else {
      out.write(reinterpret_cast<const char*>(c.data()), static_cast<std::streamsize>(c.numel() * 4));
    }
    if (!out.flush()) G2P_FAIL(path, ": write failed (disk full?)");
  });
}

Shape NpyShape(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) G2P_FAIL(path, ": cannot open");
  return ReadHeader(in, path).shape;
}

namespace {

// The header of an open file, checked against what a float reader needs and the file's size.
Header CheckedHeader(std::ifstream& in, const std::string& path, size_t* bytes) {
  const Header h = ReadHeader(in, path);
  if (h.dtype != "<f4" && h.dtype != "<f2")
    G2P_FAIL(path, ": dtype '", h.dtype, "', expected little-endian float32 '<f4' or float16 '<f2'");
  if (h.fortran) G2P_FAIL(path, ": Fortran order, expected C order (numpy.ascontiguousarray)");
  if (!ShapeWithin(h.shape, int64_t{1} << 40))  // a terabyte of values is no feature file
    G2P_FAIL(path, ": shape ", ShapeTuple(h.shape), " is implausibly large");
  *bytes = static_cast<size_t>(NumElements(h.shape)) * (h.dtype == "<f2" ? 2 : 4);
  in.seekg(0, std::ios::end);
  const size_t size = static_cast<size_t>(in.tellg());
  if (size != h.data_offset + *bytes)
    G2P_FAIL(path, ": holds ", size - h.data_offset, " data bytes, expected ", *bytes, " for shape ",
             ShapeTuple(h.shape), " (truncated?)");
  return h;
}

}  // namespace

NpyLayout ReadNpyLayout(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) G2P_FAIL(path, ": cannot open");
  size_t bytes = 0;
  const Header h = CheckedHeader(in, path, &bytes);
  return {h.shape, h.dtype == "<f2", h.data_offset};
}

Tensor LoadNpy(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) G2P_FAIL(path, ": cannot open");
  size_t bytes = 0;
  const Header h = CheckedHeader(in, path, &bytes);
  Tensor t = Tensor::Empty(h.shape);
  in.seekg(static_cast<std::streamoff>(h.data_offset));
  if (h.dtype == "<f4") {
    in.read(reinterpret_cast<char*>(t.data()), static_cast<std::streamsize>(bytes));
  } else {
    std::vector<uint16_t> raw(t.numel());
    in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(bytes));
    for (int64_t i = 0; i < t.numel(); ++i) t.data()[i] = HalfToFloat(raw[i]);
  }
  return t;
}

}  // namespace g2p
