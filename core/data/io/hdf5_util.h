// Small RAII helpers over HDF5's C API for the project's file formats (recordings, labels,
// demos). Include only from .cc files: it brings in <hdf5.h>. Every failure throws g2p::Error
// naming the file and the dataset; HDF5's own error printing is silenced.
#pragma once

#include <hdf5.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/tensor/shape.h"

namespace g2p::h5 {

// An owned HDF5 identifier, closed with the matching H5?close.
class Handle {
 public:
  Handle() = default;
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() { reset(); }
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      reset();
      id_ = o.id_;
      close_ = o.close_;
      o.id_ = -1;
    }
    return *this;
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  void reset() {
    if (id_ >= 0 && close_) close_(id_);
    id_ = -1;
  }
  hid_t id_ = -1;
  herr_t (*close_)(hid_t) = nullptr;
};

// A file (or group) and the name used for it in error messages.
struct Location {
  hid_t id;
  std::string file;
};

Handle CreateFile(const std::string& path);                 // truncates
Handle OpenFile(const std::string& path);                   // read-only; a non-HDF5 or truncated file throws
Handle OpenFileForUpdate(const std::string& path);          // read-write; throws like OpenFile
void Delete(const Location& loc, const std::string& path);  // unlinks a group or dataset

bool Exists(const Location& loc, const std::string& path);          // "a/b/c": every link along the way
Handle CreateGroups(const Location& loc, const std::string& path);  // like mkdir -p; returns the last
Shape Dims(const Location& loc, const std::string& dataset);        // throws if missing

// Numeric datasets, converted to/from the memory type T by HDF5. compressed: chunked one leading
// index per chunk with deflate level 1 (for images; h5py reads it transparently).
template <typename T>
void Write(const Location& loc, const std::string& path, const Shape& dims, const T* data, bool compressed = false);
template <typename T>
std::vector<T> Read(const Location& loc, const std::string& path, Shape* dims = nullptr);

void WriteStrings(const Location& loc, const std::string& path, const std::vector<std::string>& values);
std::vector<std::string> ReadStrings(const Location& loc, const std::string& path);

// Attributes on the object at `path` ("/" for the root).
void WriteAttribute(const Location& loc, const std::string& path, const std::string& name, const std::string& value);
void WriteAttribute(const Location& loc, const std::string& path, const std::string& name, double value);
void WriteAttribute(const Location& loc, const std::string& path, const std::string& name, int64_t value);
void WriteAttribute(const Location& loc, const std::string& path, const std::string& name,
                    const std::vector<float>& values);
bool HasAttribute(const Location& loc, const std::string& path, const std::string& name);
void DeleteAttribute(const Location& loc, const std::string& path, const std::string& name);  // if present
std::string ReadStringAttribute(const Location& loc, const std::string& path, const std::string& name);
double ReadNumberAttribute(const Location& loc, const std::string& path, const std::string& name);
// A count, seed or size: an integer attribute, or a float one holding a whole number, in [lo, hi];
// anything else (2.5, 1e300, NaN) is refused naming the file, the attribute and the range, never
// cast (a cast of a double beyond int64's range is undefined).
int64_t ReadIntegerAttribute(const Location& loc, const std::string& path, const std::string& name, int64_t lo,
                             int64_t hi);
inline constexpr int64_t kMostCount = int64_t{1} << 53;  // counts: doubles hold every integer up to 2^53
inline constexpr int64_t kLeastSeed = std::numeric_limits<int64_t>::min(), kMostSeed = std::numeric_limits<int64_t>::max();
std::vector<float> ReadFloatsAttribute(const Location& loc, const std::string& path, const std::string& name);

// Compound datasets of plain structs: fields described once, HDF5 maps them by name.
struct Field {
  const char* name;
  size_t offset;
  hid_t type;  // a native type, or an array type made with ArrayType
};
Handle CompoundType(size_t size, const std::vector<Field>& fields);
Handle ArrayType(hid_t base, hsize_t length);
void WriteCompound(const Location& loc, const std::string& path, hid_t type, size_t count, const void* data);
// Reads into a buffer of count × size bytes; fields absent from the file fail.
std::vector<char> ReadCompound(const Location& loc, const std::string& path, hid_t type, size_t size, size_t* count);

}  // namespace g2p::h5
