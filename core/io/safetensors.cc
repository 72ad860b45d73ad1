// safetensors reading and writing, with validation of every header field.
#include "core/io/safetensors.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "core/io/atomic_file.h"
#include "core/io/half.h"
#include "core/nn/module.h"
#include "core/util/check.h"

namespace g2p {
namespace {

using Json = nlohmann::json;
constexpr uint64_t kMaxHeaderBytes = 100'000'000;  // the reference implementation's limit

int DtypeSize(const std::string& dtype) {
  if (dtype == "F32") return 4;
  if (dtype == "F16" || dtype == "BF16") return 2;
  if (dtype == "F64") return 8;
  return 0;
}

float Decode(const std::string& dtype, const char* p) {
  if (dtype == "F32") {
    float f;
    std::memcpy(&f, p, 4);
    return f;
  }
  if (dtype == "F64") {
    double d;
    std::memcpy(&d, p, 8);
    return static_cast<float>(d);
  }
  uint16_t h;
  std::memcpy(&h, p, 2);
  if (dtype == "F16") return HalfToFloat(h);
  const uint32_t bits = static_cast<uint32_t>(h) << 16;  // BF16: the top half of a float
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

std::vector<char> ReadAll(const std::string& path) {
  // An ifstream opens a directory and fails only on reading, with the C library's words.
  if (std::filesystem::is_directory(path))
    G2P_FAIL(path, ": is a directory (expected a .safetensors file; a g2p train run keeps RUN_DIR/policy.safetensors)");
  std::ifstream in(path, std::ios::binary);
  if (!in) G2P_FAIL(path, ": cannot open for reading");
  return std::vector<char>(std::istreambuf_iterator<char>(in), {});
}

struct Entry {
  std::string name, dtype;
  Shape shape;
  uint64_t begin = 0, end = 0;
};

// No checkpoint holds a tensor of more than 2^40 values (4 TB of float32).
constexpr int64_t kMaxSize = int64_t{1} << 40;

Entry ParseEntry(const std::string& path, const std::string& name, const Json& j) {
  auto bad = [&](const std::string& what) -> Entry {
    G2P_FAIL(path, ": tensor '", name, "': ", what);
  };
  if (!j.is_object()) return bad("header entry is not an object");
  Entry e{name, "", {}, 0, 0};
  if (!j.contains("dtype") || !j["dtype"].is_string()) return bad("missing string field 'dtype'");
  e.dtype = j["dtype"].get<std::string>();
  if (!DtypeSize(e.dtype)) return bad("dtype '" + e.dtype + "' unsupported, expected F32, F16, BF16 or F64");
  if (!j.contains("shape") || !j["shape"].is_array()) return bad("missing array field 'shape'");
  for (const auto& d : j["shape"]) {
    if (!d.is_number_unsigned()) return bad("shape holds a value that is not a non-negative integer");
    if (d.get<uint64_t>() > static_cast<uint64_t>(kMaxSize))
      return bad("shape " + j["shape"].dump() + " is implausibly large");
    e.shape.push_back(d.get<int64_t>());
  }
  if (!ShapeWithin(e.shape, kMaxSize)) return bad("shape " + j["shape"].dump() + " is implausibly large");
  const auto& off = j.value("data_offsets", Json());
  if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() || !off[1].is_number_unsigned())
    return bad("field 'data_offsets' must be [begin, end]");
  e.begin = off[0].get<uint64_t>();
  e.end = off[1].get<uint64_t>();
  const uint64_t bytes = static_cast<uint64_t>(NumElements(e.shape)) * DtypeSize(e.dtype);
  if (e.end < e.begin || e.end - e.begin != bytes)
    return bad(Str("data_offsets [", e.begin, ", ", e.end, ") hold ", e.end - e.begin, " bytes, shape ",
                   ToString(e.shape), " of ", e.dtype, " needs ", bytes));
  return e;
}

}  // namespace

void SaveSafetensors(const std::string& path, const std::map<std::string, Tensor>& tensors, StorageType storage,
                     const std::map<std::string, std::string>& metadata) {
  const bool f16 = storage == StorageType::kF16;
  const uint64_t elem = f16 ? 2 : 4;
  Json header = Json::object();
  uint64_t offset = 0;
  for (const auto& [name, t] : tensors) {
    G2P_CHECK(name != "__metadata__" && !name.empty(), name);
    const uint64_t bytes = static_cast<uint64_t>(t.numel()) * elem;
    header[name] = {{"dtype", f16 ? "F16" : "F32"}, {"shape", t.shape()}, {"data_offsets", {offset, offset + bytes}}};
    offset += bytes;
  }
  if (!metadata.empty()) header["__metadata__"] = metadata;
  std::string text = header.dump();
  text.append((8 - text.size() % 8) % 8, ' ');  // the format pads the header to 8 bytes
  WriteAtomically(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) G2P_FAIL(path, ": cannot open for writing");
    const uint64_t n = text.size();
    char len[8];
    for (int i = 0; i < 8; ++i) len[i] = static_cast<char>((n >> (8 * i)) & 0xff);
    out.write(len, 8);
    out.write(text.data(), static_cast<std::streamsize>(n));
    for (const auto& [name, t] : tensors) {
      const Tensor c = t.Contiguous();
      if (!f16) {
        out.write(reinterpret_cast<const char*>(c.data()), static_cast<std::streamsize>(c.numel() * 4));
        continue;
      }
      std::vector<uint16_t> h(c.numel());
      for (int64_t i = 0; i < c.numel(); ++i) h[i] = FloatToHalf(c.data()[i]);
      out.write(reinterpret_cast<const char*>(h.data()), static_cast<std::streamsize>(h.size() * 2));
    }
    out.flush();
    if (!out) G2P_FAIL(path, ": write failed (disk full?)");
  });
}

SafetensorsFile LoadSafetensors(const std::string& path) {
  const std::vector<char> bytes = ReadAll(path);
  if (bytes.size() < 8) G2P_FAIL(path, ": ", bytes.size(), " bytes, too short for a safetensors header length");
  uint64_t n = 0;
  for (int i = 7; i >= 0; --i) n = (n << 8) | static_cast<unsigned char>(bytes[i]);
  if (n > kMaxHeaderBytes || n > bytes.size() - 8)
    G2P_FAIL(path, ": header length ", n, " exceeds the file (", bytes.size(), " bytes): truncated or not safetensors");
  Json header;
  try {
    header = Json::parse(bytes.begin() + 8, bytes.begin() + 8 + static_cast<std::ptrdiff_t>(n));
  } catch (const std::exception& e) {
    G2P_FAIL(path, ": header is not valid JSON: ", e.what());
  }
  if (!header.is_object()) G2P_FAIL(path, ": header is not a JSON object");
  SafetensorsFile file;
  std::vector<Entry> entries;
  for (const auto& [name, j] : header.items()) {
    if (name == "__metadata__") {
      if (!j.is_object()) G2P_FAIL(path, ": __metadata__ is not an object");
      for (const auto& [k, v] : j.items()) {
        if (!v.is_string()) G2P_FAIL(path, ": __metadata__ value '", k, "' is not a string");
        file.metadata[k] = v.get<std::string>();
      }
      continue;
    }
    entries.push_back(ParseEntry(path, name, j));
  }
  // The buffers must tile the data section exactly: no gaps, overlaps or trailing bytes.
  const uint64_t data_size = bytes.size() - 8 - n;
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) { return a.begin < b.begin; });
  uint64_t expected = 0;
  for (const Entry& e : entries) {
    if (e.begin != expected)
      G2P_FAIL(path, ": tensor '", e.name, "' starts at byte ", e.begin, " of the data, expected ", expected,
               " (overlapping or gapped buffers)");
    if (e.end > data_size)
      G2P_FAIL(path, ": tensor '", e.name, "' ends at byte ", e.end, " but the data holds ", data_size,
               " (truncated file)");
    expected = e.end;
  }
  if (expected != data_size) G2P_FAIL(path, ": ", data_size - expected, " bytes after the last tensor");
  const char* data = bytes.data() + 8 + n;
  for (const Entry& e : entries) {
    Tensor t = Tensor::Empty(e.shape);
    const int size = DtypeSize(e.dtype);
    for (int64_t i = 0; i < t.numel(); ++i) t.data()[i] = Decode(e.dtype, data + e.begin + i * size);
    file.tensors[e.name] = std::move(t);
  }
  return file;
}

void SaveModule(const Module& module, const std::string& path, StorageType storage,
                const std::map<std::string, std::string>& metadata) {
  SaveSafetensors(path, module.State(), storage, metadata);
}

void LoadModule(Module& module, const std::string& path) {
  module.LoadState(LoadSafetensors(path).tensors, path);
}

}  // namespace g2p
