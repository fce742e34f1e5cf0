// Internal helpers of the io writers (not a public API): atomic replacement of output files and thin,
// checked wrappers of the HDF5 C API. Every helper throws std::runtime_error with a short reason; the public
// functions turn it into InputError("<path>: cannot read|write <what>: <reason>").
#pragma once
#include <fcntl.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "solver/types.hpp"

namespace cp::io {

// A JSON string literal (quotes, backslashes and control characters escaped).
inline std::string json_string(const std::string& s) {
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') o += '\\', o += c;
    else if ((unsigned char)c < 0x20) {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", (unsigned)(unsigned char)c);
      o += b;
    } else o += c;
  }
  return o + "\"";
}
// The temporary sits next to the target so that rename() stays within one file system (atomic on POSIX);
// the pid keeps two processes writing the same path from clobbering each other's temporary.
inline std::string tmp_path(const std::string& path) { return path + ".tmp." + std::to_string(::getpid()); }

inline std::string errno_text(int e) { return e ? std::strerror(e) : "unknown error"; }

// fsync before rename: after a crash the target holds the old or the new content, never a torn file.
inline void commit_tmp(const std::string& tmp, const std::string& path) {
  const int fd = ::open(tmp.c_str(), O_RDONLY);
  if (fd < 0 || ::fsync(fd) != 0) {
    const int e = errno;
    if (fd >= 0) ::close(fd);
    throw std::runtime_error("cannot flush " + tmp + ": " + errno_text(e));
  }
  ::close(fd);
  if (std::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error("cannot rename " + tmp + ": " + errno_text(errno));
}

// Replace `path` by `text` atomically; on failure the old file is intact and no temporary is left behind.
inline void write_text_atomic(const std::string& path, const std::string& text, const std::string& what) {
  const std::string tmp = tmp_path(path);
  try {
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw std::runtime_error("cannot create " + tmp + ": " + errno_text(errno));
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    const int e = errno;
    if (std::fclose(f) != 0 || !ok) throw std::runtime_error("write failed: " + errno_text(ok ? errno : e));
    commit_tmp(tmp, path);
  } catch (const std::exception& ex) {
    std::remove(tmp.c_str());
    throw InputError(path + ": cannot write " + what + ": " + ex.what());
  }
}

// Owning HDF5 identifier with its close function; close() explicitly when the result matters (files).
class H5 {
 public:
  using Closer = herr_t (*)(hid_t);
  H5(hid_t id, Closer c, const std::string& what) : id_(id), close_(c) {
    if (id < 0) throw std::runtime_error(what);
  }
  H5(H5&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
  ~H5() {
    if (id_ >= 0) close_(id_);
  }
  operator hid_t() const { return id_; }
  void close(const std::string& what) {
    const herr_t r = close_(id_);
    id_ = -1;
    if (r < 0) throw std::runtime_error(what);
  }

 private:
  hid_t id_;
  Closer close_;
};

inline void check(herr_t r, const std::string& what) {
  if (r < 0) throw std::runtime_error(what);
}

// Memory and file types: little-endian IEEE 64-bit doubles are the native layout on the supported targets,
// so values round-trip bit for bit (no conversion happens).
template <class T> struct H5Type;
template <> struct H5Type<double> { static hid_t mem() { return H5T_NATIVE_DOUBLE; } static hid_t file() { return H5T_IEEE_F64LE; } };
template <> struct H5Type<uint64_t> { static hid_t mem() { return H5T_NATIVE_UINT64; } static hid_t file() { return H5T_STD_U64LE; } };
template <> struct H5Type<int64_t> { static hid_t mem() { return H5T_NATIVE_INT64; } static hid_t file() { return H5T_STD_I64LE; } };
template <> struct H5Type<int32_t> { static hid_t mem() { return H5T_NATIVE_INT32; } static hid_t file() { return H5T_STD_I32LE; } };

// Creation property lists without object modification times (HDF5 stores them by default): identical runs
// write identical bytes (issue 15). cls: H5P_FILE_CREATE (the root group), H5P_GROUP_CREATE, H5P_DATASET_CREATE.
inline H5 untimed(hid_t cls) {
  H5 pl(H5Pcreate(cls), H5Pclose, "cannot create a property list");
  check(H5Pset_obj_track_times(pl, 0), "cannot switch off object times");
  return pl;
}
// H5Fcreate (truncating) with an untimed root group; a negative id on failure, as H5Fcreate.
inline hid_t file_create(const std::string& path) {
  const H5 fcpl = untimed(H5P_FILE_CREATE);
  return H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
}
inline H5 group_create(hid_t loc, const std::string& name) {
  const H5 gcpl = untimed(H5P_GROUP_CREATE);
  return H5(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose, "cannot create group " + name);
}
inline H5 group_open(hid_t loc, const std::string& name) {
  return H5(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), H5Gclose, "missing group " + name);
}
inline bool exists(hid_t loc, const std::string& name) { return H5Lexists(loc, name.c_str(), H5P_DEFAULT) > 0; }

// Dataset of rows x cols values (cols == 0: one-dimensional).
template <class T> void write_array(hid_t loc, const std::string& name, const T* data, size_t rows, size_t cols = 0) {
  const hsize_t dims[2] = {rows, cols};
  H5 space(H5Screate_simple(cols ? 2 : 1, dims, nullptr), H5Sclose, "cannot create dataspace");
  const H5 dcpl = untimed(H5P_DATASET_CREATE);
  H5 ds(H5Dcreate2(loc, name.c_str(), H5Type<T>::file(), space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose,
        "cannot create dataset " + name);
  if (rows * (cols ? cols : 1) > 0) check(H5Dwrite(ds, H5Type<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "cannot write " + name);
}
template <class T> void write_array(hid_t loc, const std::string& name, const std::vector<T>& v) {
  write_array(loc, name, v.data(), v.size());
}
static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are written as n x 3 doubles");
inline void write_vec3(hid_t loc, const std::string& name, const std::vector<Vec3>& v) {
  write_array(loc, name, v.empty() ? nullptr : v[0].data(), v.size(), 3);
}

// Read a dataset that must have `cols` columns (0: one-dimensional); returns the values, rows in `rows`.
template <class T> std::vector<T> read_array(hid_t loc, const std::string& name, size_t cols = 0, size_t* rows = nullptr) {
  H5 ds(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, "missing dataset " + name);
  H5 space(H5Dget_space(ds), H5Sclose, "bad dataspace of " + name);
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank != (cols ? 2 : 1)) throw std::runtime_error("dataset " + name + " has the wrong rank");
  H5Sget_simple_extent_dims(space, dims, nullptr);
  if (cols && dims[1] != cols) throw std::runtime_error("dataset " + name + " has the wrong number of columns");
  std::vector<T> out(dims[0] * (cols ? cols : 1));
  if (!out.empty()) check(H5Dread(ds, H5Type<T>::mem(), H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()), "cannot read " + name);
  if (rows) *rows = dims[0];
  return out;
}
inline std::vector<Vec3> read_vec3(hid_t loc, const std::string& name) {
  const std::vector<double> a = read_array<double>(loc, name, 3);
  std::vector<Vec3> v(a.size() / 3);
  for (size_t k = 0; k < v.size(); ++k) v[k] = Vec3(a[3 * k], a[3 * k + 1], a[3 * k + 2]);
  return v;
}

// Strings are fixed-length (longest entry, NUL padded): portable to h5py/h5dump and no vlen memory to reclaim.
inline H5 string_type(size_t len) {
  H5 t(H5Tcopy(H5T_C_S1), H5Tclose, "cannot create string type");
  check(H5Tset_size(t, std::max<size_t>(1, len)), "cannot size string type");
  check(H5Tset_strpad(t, H5T_STR_NULLPAD), "cannot pad string type");
  return t;
}
inline void write_strings(hid_t loc, const std::string& name, const std::vector<std::string>& v) {
  size_t len = 1;
  for (const auto& s : v) len = std::max(len, s.size());
  std::vector<char> buf(v.size() * len, '\0');
  for (size_t k = 0; k < v.size(); ++k) std::memcpy(buf.data() + k * len, v[k].data(), v[k].size());
  H5 t = string_type(len);
  const hsize_t dims[1] = {v.size()};
  H5 space(H5Screate_simple(1, dims, nullptr), H5Sclose, "cannot create dataspace");
  const H5 dcpl = untimed(H5P_DATASET_CREATE);
  H5 ds(H5Dcreate2(loc, name.c_str(), t, space, H5P_DEFAULT, dcpl, H5P_DEFAULT), H5Dclose, "cannot create dataset " + name);
  if (!v.empty()) check(H5Dwrite(ds, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "cannot write " + name);
}
// Reads fixed-length and variable-length (h5py's default) string datasets alike, ASCII or UTF-8.
inline std::vector<std::string> read_strings(hid_t loc, const std::string& name) {
  H5 ds(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), H5Dclose, "missing dataset " + name);
  H5 ft(H5Dget_type(ds), H5Tclose, "bad type of " + name);
  if (H5Tget_class(ft) != H5T_STRING) throw std::runtime_error(name + " is not a string dataset");
  H5 space(H5Dget_space(ds), H5Sclose, "bad dataspace of " + name);
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  if (n < 0) throw std::runtime_error("bad dataspace of " + name);
  if (H5Tis_variable_str(ft) > 0) {
    H5 mt(H5Tcopy(H5T_C_S1), H5Tclose, "cannot create string type");
    check(H5Tset_size(mt, H5T_VARIABLE), "cannot size string type");
    check(H5Tset_cset(mt, H5Tget_cset(ft)), "cannot set the character set");  // HDF5 converts no ASCII <-> UTF-8
    std::vector<char*> p((size_t)n, nullptr);
    if (n > 0) check(H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, p.data()), "cannot read " + name);
    std::vector<std::string> out((size_t)n);
    for (size_t k = 0; k < out.size(); ++k) {
      out[k] = p[k] ? p[k] : "";
      H5free_memory(p[k]);
    }
    return out;
  }
  const size_t len = H5Tget_size(ft);
  std::vector<char> buf((size_t)n * len + 1, '\0');
  H5 mt = string_type(len);
  check(H5Tset_cset(mt, H5Tget_cset(ft)), "cannot set the character set");
  if (n > 0) check(H5Dread(ds, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, buf.data()), "cannot read " + name);
  std::vector<std::string> out((size_t)n);
  for (size_t k = 0; k < out.size(); ++k) out[k] = std::string(buf.data() + k * len, strnlen(buf.data() + k * len, len));
  return out;
}

// Scalar attributes.
template <class T> void set_attr(hid_t loc, const std::string& name, T value) {
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "cannot create dataspace");
  H5 a(H5Acreate2(loc, name.c_str(), H5Type<T>::file(), space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "cannot create attribute " + name);
  check(H5Awrite(a, H5Type<T>::mem(), &value), "cannot write attribute " + name);
}
inline void set_attr(hid_t loc, const std::string& name, const std::string& value) {
  H5 t = string_type(value.size());
  H5 space(H5Screate(H5S_SCALAR), H5Sclose, "cannot create dataspace");
  H5 a(H5Acreate2(loc, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "cannot create attribute " + name);
  std::vector<char> buf(std::max<size_t>(1, value.size()), '\0');
  std::memcpy(buf.data(), value.data(), value.size());
  check(H5Awrite(a, t, buf.data()), "cannot write attribute " + name);
}
inline void set_attr(hid_t loc, const std::string& name, const char* value) { set_attr(loc, name, std::string(value)); }

// A one-dimensional string attribute (fixed-length, NUL padded, as write_strings): e.g. the labels of an array.
inline void set_attr_strings(hid_t loc, const std::string& name, const std::vector<std::string>& v) {
  size_t len = 1;
  for (const auto& s : v) len = std::max(len, s.size());
  std::vector<char> buf(std::max<size_t>(1, v.size()) * len, '\0');
  for (size_t k = 0; k < v.size(); ++k) std::memcpy(buf.data() + k * len, v[k].data(), v[k].size());
  H5 t = string_type(len);
  const hsize_t dims[1] = {v.size()};
  H5 space(H5Screate_simple(1, dims, nullptr), H5Sclose, "cannot create dataspace");
  H5 a(H5Acreate2(loc, name.c_str(), t, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose, "cannot create attribute " + name);
  if (!v.empty()) check(H5Awrite(a, t, buf.data()), "cannot write attribute " + name);
}
// The `units` and `description` attributes every dataset carries (issue 16: HDFView, h5dump, h5py show them).
inline void describe(hid_t loc, const std::string& dataset, const std::string& units, const std::string& description) {
  H5 ds(H5Dopen2(loc, dataset.c_str(), H5P_DEFAULT), H5Dclose, "cannot open dataset " + dataset);
  set_attr(ds, "units", units);
  set_attr(ds, "description", description);
}

template <class T> T get_attr(hid_t loc, const std::string& name) {
  if (H5Aexists(loc, name.c_str()) <= 0) throw std::runtime_error("missing attribute " + name);
  H5 a(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose, "cannot open attribute " + name);
  T v{};
  check(H5Aread(a, H5Type<T>::mem(), &v), "cannot read attribute " + name);
  return v;
}
// Reads fixed-length and variable-length (h5py default) string attributes alike, ASCII or UTF-8.
inline std::string get_attr_string(hid_t loc, const std::string& name) {
  if (H5Aexists(loc, name.c_str()) <= 0) throw std::runtime_error("missing attribute " + name);
  H5 a(H5Aopen(loc, name.c_str(), H5P_DEFAULT), H5Aclose, "cannot open attribute " + name);
  H5 ft(H5Aget_type(a), H5Tclose, "bad type of attribute " + name);
  if (H5Tget_class(ft) != H5T_STRING) throw std::runtime_error("attribute " + name + " is not a string");
  if (H5Tis_variable_str(ft) > 0) {
    H5 mt(H5Tcopy(H5T_C_S1), H5Tclose, "cannot create string type");
    check(H5Tset_size(mt, H5T_VARIABLE), "cannot size string type");
    check(H5Tset_cset(mt, H5Tget_cset(ft)), "cannot set the character set");  // HDF5 converts no ASCII <-> UTF-8
    char* p = nullptr;
    check(H5Aread(a, mt, &p), "cannot read attribute " + name);
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  const size_t len = H5Tget_size(ft);
  std::vector<char> buf(len + 1, '\0');
  H5 mt = string_type(len);
  check(H5Tset_cset(mt, H5Tget_cset(ft)), "cannot set the character set");
  check(H5Aread(a, mt, buf.data()), "cannot read attribute " + name);
  return std::string(buf.data(), strnlen(buf.data(), len));
}

}  // namespace cp::io
