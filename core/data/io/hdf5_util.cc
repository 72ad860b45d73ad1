// HDF5 helpers: files, groups, datasets, attributes and compound types with clear errors.
#include "core/data/io/hdf5_util.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include "core/util/check.h"

namespace g2p::h5 {
namespace {

// HDF5 prints a stack for every failed call by default; our errors say what went wrong instead.
// The thread-safe build keeps that setting per thread, so every thread silences its own.
// The library's atexit cleanup is declined: an error thrown on one thread of a parallel read
// leaves that thread's error stack registered, and the cleanup then reports "infinite loop
// closing library" after our message. Every handle is closed by its owner (Handle), so there is
// nothing left for it to flush.
struct Silence {
  Silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
void Quiet() {
  static const bool no_atexit = [] {
    return H5dont_atexit() >= 0;
  }();
  (void)no_atexit;
  thread_local Silence once;
}

// Object creation properties without timestamps: HDF5 stores creation and modification
// times by default, so the same content written twice would differ byte for byte.
Handle UntimedProperties(hid_t cls) {
  Handle p(H5Pcreate(cls), H5Pclose);
  H5Pset_obj_track_times(p.get(), false);
  return p;
}

[[noreturn]] void Fail(const Location& loc, const std::string& path, const std::string& what) {
  G2P_FAIL(loc.file, ": ", path, ": ", what);
}

template <typename T>
hid_t NativeType();
template <>
hid_t NativeType<float>() {
  return H5T_NATIVE_FLOAT;
}
template <>
hid_t NativeType<double>() {
  return H5T_NATIVE_DOUBLE;
}
template <>
hid_t NativeType<uint8_t>() {
  return H5T_NATIVE_UINT8;
}
template <>
hid_t NativeType<int16_t>() {
  return H5T_NATIVE_INT16;
}
template <>
hid_t NativeType<int32_t>() {
  return H5T_NATIVE_INT32;
}
template <>
hid_t NativeType<uint32_t>() {
  return H5T_NATIVE_UINT32;
}
template <>
hid_t NativeType<int64_t>() {
  return H5T_NATIVE_INT64;
}

Handle OpenDataset(const Location& loc, const std::string& path) {
  Quiet();
  if (!Exists(loc, path)) Fail(loc, path, "missing dataset");
  Handle d(H5Dopen2(loc.id, path.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) Fail(loc, path, "cannot open dataset");
  return d;
}

Handle OpenObject(const Location& loc, const std::string& path) {
  Quiet();
  if (path != "/" && !Exists(loc, path)) Fail(loc, path, "missing");
  Handle o(H5Oopen(loc.id, path.c_str(), H5P_DEFAULT), H5Oclose);
  if (!o.valid()) Fail(loc, path, "cannot open");
  return o;
}

Handle SimpleSpace(const Shape& dims) {
  std::vector<hsize_t> d(dims.begin(), dims.end());
  return Handle(H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr), H5Sclose);
}

Handle NewDataset(const Location& loc, const std::string& path, hid_t file_type, const Shape& dims,
                  bool compressed = false) {
  Quiet();
  const auto slash = path.rfind('/');
  if (slash != std::string::npos && slash > 0) CreateGroups(loc, path.substr(0, slash));
  Handle space = SimpleSpace(dims);
  const Handle dcpl = UntimedProperties(H5P_DATASET_CREATE);
  if (compressed && !dims.empty() && NumElements(dims) > 0) {
    // One chunk per leading index (a frame of images): readers that want one frame read one chunk.
    std::vector<hsize_t> chunk(dims.begin(), dims.end());
    chunk[0] = 1;
    H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data());
    H5Pset_deflate(dcpl.get(), 1);
  }
  Handle d(H5Dcreate2(loc.id, path.c_str(), file_type, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) Fail(loc, path, "cannot create dataset");
  return d;
}

Handle StringType() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

Handle NewAttribute(const Location& loc, const std::string& path, const std::string& name, hid_t type,
                    const Shape& dims) {
  Handle obj = OpenObject(loc, path);
  if (H5Aexists(obj.get(), name.c_str()) > 0) H5Adelete(obj.get(), name.c_str());
  Handle space = dims.empty() ? Handle(H5Screate(H5S_SCALAR), H5Sclose) : SimpleSpace(dims);
  Handle a(H5Acreate2(obj.get(), name.c_str(), type, space.get(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
  if (!a.valid()) Fail(loc, path, "cannot create attribute '" + name + "'");
  return a;
}

Handle OpenAttribute(const Location& loc, const std::string& path, const std::string& name) {
  Handle obj = OpenObject(loc, path);
  if (H5Aexists(obj.get(), name.c_str()) <= 0) Fail(loc, path, "missing attribute '" + name + "'");
  return Handle(H5Aopen(obj.get(), name.c_str(), H5P_DEFAULT), H5Aclose);
}

}  // namespace

Handle CreateFile(const std::string& path) {
  Quiet();
  // The root group, too, without timestamps (see UntimedProperties).
  Handle fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
  H5Pset_obj_track_times(fcpl.get(), false);
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl.get(), H5P_DEFAULT), H5Fclose);
  if (!f.valid()) G2P_FAIL(path, ": cannot create HDF5 file");
  return f;
}

namespace {

Handle Open(const std::string& path, unsigned mode, const char* damaged) {
  Quiet();
  if (H5Fis_hdf5(path.c_str()) <= 0) G2P_FAIL(path, ": not an HDF5 file (missing, truncated or another format)");
  Handle f(H5Fopen(path.c_str(), mode, H5P_DEFAULT), H5Fclose);
  if (!f.valid()) G2P_FAIL(path, damaged);
  return f;
}

}  // namespace

Handle OpenFile(const std::string& path) {
  return Open(path, H5F_ACC_RDONLY, ": cannot open HDF5 file (truncated or damaged)");
}

Handle OpenFileForUpdate(const std::string& path) {
  return Open(path, H5F_ACC_RDWR, ": cannot open HDF5 file for update (truncated, damaged or read-only)");
}

void Delete(const Location& loc, const std::string& path) {
  if (H5Ldelete(loc.id, path.c_str(), H5P_DEFAULT) < 0) Fail(loc, path, "cannot delete");
}

bool Exists(const Location& loc, const std::string& path) {
  Quiet();
  std::string prefix;
  std::stringstream ss(path);
  std::string part;
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    prefix += (prefix.empty() && path[0] != '/' ? "" : "/") + part;
    if (H5Lexists(loc.id, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

Handle CreateGroups(const Location& loc, const std::string& path) {
  Quiet();
  std::string prefix;
  std::stringstream ss(path);
  std::string part;
  Handle last;
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    prefix += "/" + part;
    if (H5Lexists(loc.id, prefix.c_str(), H5P_DEFAULT) > 0) {
      last = Handle(H5Gopen2(loc.id, prefix.c_str(), H5P_DEFAULT), H5Gclose);
    } else {
      const Handle gcpl = UntimedProperties(H5P_GROUP_CREATE);
      last = Handle(H5Gcreate2(loc.id, prefix.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose);
    }
    if (!last.valid()) Fail(loc, prefix, "cannot create group");
  }
  return last;
}

// A dataset's declared size against its file's: HDF5 lets a few bytes declare terabytes (a space
// never written holds its fill value), which a reader would try to allocate. Far beyond any
// compression our writers reach (1024×, or 1 GiB whatever the file) is a damaged or hostile file.
void CheckPlausibleSize(const Location& loc, const std::string& path, const Shape& shape, size_t element_bytes) {
  double bytes = static_cast<double>(element_bytes);
  for (int64_t d : shape) bytes *= static_cast<double>(d);
  hsize_t file_bytes = 0;
  const hid_t file = H5Iget_file_id(loc.id);
  if (file >= 0) {
    H5Fget_filesize(file, &file_bytes);
    H5Fclose(file);
  }
  const double limit = std::max(double{1 << 30}, 1024.0 * static_cast<double>(file_bytes));
  if (bytes > limit)
    Fail(loc, path,
         Str("declares ", ToString(shape), " (", bytes / (1 << 20), " MiB) in a file of ", file_bytes,
             " bytes: damaged or not written by a demos, labels or recording writer"));
}

Shape Dims(const Location& loc, const std::string& dataset) {
  Handle d = OpenDataset(loc, dataset);
  Handle space(H5Dget_space(d.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  std::vector<hsize_t> dims(std::max(rank, 0));
  H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return Shape(dims.begin(), dims.end());
}

template <typename T>
void Write(const Location& loc, const std::string& path, const Shape& dims, const T* data, bool compressed) {
  G2P_CHECK(static_cast<int64_t>(NumElements(dims)) >= 0, ToString(dims));
  Handle d = NewDataset(loc, path, NativeType<T>(), dims, compressed);
  if (NumElements(dims) > 0 && H5Dwrite(d.get(), NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    Fail(loc, path, "write failed");
}

template <typename T>
std::vector<T> Read(const Location& loc, const std::string& path, Shape* dims) {
  const Shape shape = Dims(loc, path);
  Handle d = OpenDataset(loc, path);
  Handle type(H5Dget_type(d.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) Fail(loc, path, "holds non-numeric data");
  CheckPlausibleSize(loc, path, shape, sizeof(T));
  std::vector<T> out(NumElements(shape));
  if (!out.empty() && H5Dread(d.get(), NativeType<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
    Fail(loc, path, "read failed (truncated or damaged data)");
  if (dims) *dims = shape;
  return out;
}

void WriteStrings(const Location& loc, const std::string& path, const std::vector<std::string>& values) {
  Handle type = StringType();
  Handle d = NewDataset(loc, path, type.get(), {static_cast<int64_t>(values.size())});
  std::vector<const char*> ptrs;
  for (const auto& v : values) ptrs.push_back(v.c_str());
  if (!ptrs.empty() && H5Dwrite(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0)
    Fail(loc, path, "write failed");
}

std::vector<std::string> ReadStrings(const Location& loc, const std::string& path) {
  const Shape shape = Dims(loc, path);
  if (shape.size() != 1) Fail(loc, path, "has shape " + ToString(shape) + ", expected (N) strings");
  Handle d = OpenDataset(loc, path);
  Handle ftype(H5Dget_type(d.get()), H5Tclose);
  if (H5Tget_class(ftype.get()) != H5T_STRING) Fail(loc, path, "does not hold strings");
  CheckPlausibleSize(loc, path, shape, std::max<size_t>(H5Tget_size(ftype.get()), 1));
  std::vector<std::string> out;
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Handle type = StringType();
    std::vector<char*> ptrs(shape[0], nullptr);
    if (!ptrs.empty() && H5Dread(d.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0)
      Fail(loc, path, "read failed");
    for (char* p : ptrs) out.emplace_back(p ? p : "");
    Handle space(H5Dget_space(d.get()), H5Sclose);
    if (!ptrs.empty()) H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, ptrs.data());
  } else {  // fixed-length strings, as some writers (numpy 'S' arrays) produce
    const size_t len = H5Tget_size(ftype.get());
    std::vector<char> buf(shape[0] * len);
    if (!buf.empty() && H5Dread(d.get(), ftype.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
      Fail(loc, path, "read failed");
    for (int64_t i = 0; i < shape[0]; ++i) out.emplace_back(buf.data() + i * len, strnlen(buf.data() + i * len, len));
  }
  return out;
}

void WriteAttribute(const Location& loc, const std::string& path, const std::string& name, const std::string& value) {
  Handle type = StringType();
  Handle a = NewAttribute(loc, path, name, type.get(), {});
  const char* p = value.c_str();
  H5Awrite(a.get(), type.get(), &p);
}

void WriteAttribute(const Location& loc, const std::string& path, const std::string& name, double value) {
  Handle a = NewAttribute(loc, path, name, H5T_NATIVE_DOUBLE, {});
  H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value);
}

void WriteAttribute(const Location& loc, const std::string& path, const std::string& name, int64_t value) {
  Handle a = NewAttribute(loc, path, name, H5T_NATIVE_INT64, {});
  H5Awrite(a.get(), H5T_NATIVE_INT64, &value);
}

void WriteAttribute(const Location& loc, const std::string& path, const std::string& name,
                    const std::vector<float>& values) {
  Handle a = NewAttribute(loc, path, name, H5T_NATIVE_FLOAT, {static_cast<int64_t>(values.size())});
  if (!values.empty()) H5Awrite(a.get(), H5T_NATIVE_FLOAT, values.data());
}

bool HasAttribute(const Location& loc, const std::string& path, const std::string& name) {
  Handle obj = OpenObject(loc, path);
  return H5Aexists(obj.get(), name.c_str()) > 0;
}

void DeleteAttribute(const Location& loc, const std::string& path, const std::string& name) {
  Handle obj = OpenObject(loc, path);
  if (H5Aexists(obj.get(), name.c_str()) > 0 && H5Adelete(obj.get(), name.c_str()) < 0)
    Fail(loc, path, "cannot delete attribute '" + name + "'");
}

// An attribute read as one value must hold one: a read of N into one value's buffer overflows it.
void ExpectOneValue(const Location& loc, const std::string& path, const std::string& name, hid_t attribute) {
  Handle space(H5Aget_space(attribute), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n != 1) Fail(loc, path, Str("attribute '", name, "' holds ", n, " values, expected one"));
}

std::string ReadStringAttribute(const Location& loc, const std::string& path, const std::string& name) {
  Handle a = OpenAttribute(loc, path, name);
  Handle ftype(H5Aget_type(a.get()), H5Tclose);
  if (H5Tget_class(ftype.get()) != H5T_STRING) Fail(loc, path, "attribute '" + name + "' is not a string");
  ExpectOneValue(loc, path, name, a.get());
  if (H5Tis_variable_str(ftype.get()) > 0) {
    Handle type = StringType();
    char* p = nullptr;
    if (H5Aread(a.get(), type.get(), &p) < 0) Fail(loc, path, "attribute '" + name + "' cannot be read");
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  std::vector<char> buf(H5Tget_size(ftype.get()) + 1, '\0');
  if (H5Aread(a.get(), ftype.get(), buf.data()) < 0) Fail(loc, path, "attribute '" + name + "' cannot be read");
  return std::string(buf.data());
}

namespace {
// A one-value numeric attribute, opened, and its stored type.
std::pair<Handle, Handle> OpenNumberAttribute(const Location& loc, const std::string& path, const std::string& name) {
  Handle a = OpenAttribute(loc, path, name);
  Handle ftype(H5Aget_type(a.get()), H5Tclose);
  const H5T_class_t cls = H5Tget_class(ftype.get());
  if (cls != H5T_INTEGER && cls != H5T_FLOAT) Fail(loc, path, "attribute '" + name + "' is not a number");
  ExpectOneValue(loc, path, name, a.get());
  return {std::move(a), std::move(ftype)};
}
}  // namespace

double ReadNumberAttribute(const Location& loc, const std::string& path, const std::string& name) {
  const auto [a, ftype] = OpenNumberAttribute(loc, path, name);
  double v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v) < 0) Fail(loc, path, "attribute '" + name + "' cannot be read");
  return v;
}

int64_t ReadIntegerAttribute(const Location& loc, const std::string& path, const std::string& name, int64_t lo,
                             int64_t hi) {
  const auto [a, ftype] = OpenNumberAttribute(loc, path, name);
  const bool integer = H5Tget_class(ftype.get()) == H5T_INTEGER;
  const auto refuse = [&](const std::string& value) {
    Fail(loc, path, Str("attribute '", name, "' is ", value, ", expected a whole number in [", lo, ", ", hi, "]"));
  };
  int64_t v = 0;
  if (integer && H5Tget_sign(ftype.get()) == H5T_SGN_2 && H5Tget_size(ftype.get()) <= 8) {
    if (H5Aread(a.get(), H5T_NATIVE_INT64, &v) < 0) Fail(loc, path, "attribute '" + name + "' cannot be read");
  } else {  // a float, or an unsigned integer that may not fit int64: read as double, checked before the cast
    double d = 0;
    if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &d) < 0) Fail(loc, path, "attribute '" + name + "' cannot be read");
    if (!(d >= -0x1p63 && d < 0x1p63) || d != std::floor(d)) refuse(Str(d));
    v = static_cast<int64_t>(d);
  }
  if (v < lo || v > hi) refuse(Str(v));
  return v;
}

std::vector<float> ReadFloatsAttribute(const Location& loc, const std::string& path, const std::string& name) {
  Handle a = OpenAttribute(loc, path, name);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  const hssize_t n = H5Sget_simple_extent_npoints(space.get());
  std::vector<float> out(std::max<hssize_t>(n, 0));
  if (!out.empty()) H5Aread(a.get(), H5T_NATIVE_FLOAT, out.data());
  return out;
}

Handle CompoundType(size_t size, const std::vector<Field>& fields) {
  Handle t(H5Tcreate(H5T_COMPOUND, size), H5Tclose);
  for (const auto& f : fields) H5Tinsert(t.get(), f.name, f.offset, f.type);
  return t;
}

Handle ArrayType(hid_t base, hsize_t length) {
  return Handle(H5Tarray_create2(base, 1, &length), H5Tclose);
}

void WriteCompound(const Location& loc, const std::string& path, hid_t type, size_t count, const void* data) {
  // Stored packed: HDF5 then converts field by field, so a struct's padding bytes (whatever
  // memory held) never reach the file and equal content gives equal files.
  Handle packed(H5Tcopy(type), H5Tclose);
  H5Tpack(packed.get());
  Handle d = NewDataset(loc, path, packed.get(), {static_cast<int64_t>(count)});
  if (count > 0 && H5Dwrite(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0) Fail(loc, path, "write failed");
}

std::vector<char> ReadCompound(const Location& loc, const std::string& path, hid_t type, size_t size, size_t* count) {
  const Shape shape = Dims(loc, path);
  if (shape.size() != 1) Fail(loc, path, "has shape " + ToString(shape) + ", expected a 1-D table");
  Handle d = OpenDataset(loc, path);
  Handle ftype(H5Dget_type(d.get()), H5Tclose);
  if (H5Tget_class(ftype.get()) != H5T_COMPOUND) Fail(loc, path, "is not a compound (table) dataset");
  const int want = H5Tget_nmembers(type);
  for (int i = 0; i < want; ++i) {
    char* name = H5Tget_member_name(type, static_cast<unsigned>(i));
    const bool present = H5Tget_member_index(ftype.get(), name) >= 0;
    const std::string field = name;
    H5free_memory(name);
    if (!present) Fail(loc, path, "lacks field '" + field + "'");
  }
  CheckPlausibleSize(loc, path, shape, size);
  std::vector<char> buf(shape[0] * size);
  if (!buf.empty() && H5Dread(d.get(), type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()) < 0)
    Fail(loc, path, "read failed");
  *count = static_cast<size_t>(shape[0]);
  return buf;
}

#define G2P_H5_INST(T)                                                                       \
  template void Write<T>(const Location&, const std::string&, const Shape&, const T*, bool); \
  template std::vector<T> Read<T>(const Location&, const std::string&, Shape*);
G2P_H5_INST(float)
G2P_H5_INST(double)
G2P_H5_INST(uint8_t)
G2P_H5_INST(int16_t)
G2P_H5_INST(int32_t)
G2P_H5_INST(uint32_t)
G2P_H5_INST(int64_t)
#undef G2P_H5_INST

}  // namespace g2p::h5
