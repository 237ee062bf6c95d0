// HDF5 helpers that cdmp's HDF5 reader (hdf5.cpp) and the robomimic reader (robomimic.cpp)
// share: owned identifiers of libhdf5's C API, quiet errors, file images read in place, and typed
// reads whose failures become DataErrors naming the object. Private to src/io.
//
// The C API, not HDF5's C++ API: the C++ library builds its constant objects (property lists,
// predefined types) in static constructors, which initialize libhdf5 when a tool starts, HDF5
// file or not (issue 18: a third of the start-up of `cdmp-fit --version`). The C library
// initializes itself on its first call. A failed call throws Hdf5Failure with the detail the C++
// API's exceptions gave for the same call ("H5Dopen2 failed"), so the messages stay as they were.
#pragma once

#include <fmt/format.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cdmp/error.hpp"
#include "cdmp/io/trajectory_io.hpp"

// libhdf5's headers do not compile cleanly under the project's warnings.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wold-style-cast"
#pragma GCC diagnostic ignored "-Wpedantic"
#include <hdf5.h>
namespace cdmp::io::hdf5_detail {
// HDF5's macros for these expand to C casts (and the types' to a call of H5open): take their
// values here, when they are needed.
inline constexpr std::size_t kH5Variable = H5T_VARIABLE;
inline constexpr hid_t kH5DefaultList = H5P_DEFAULT;
inline constexpr hid_t kH5DefaultStack = H5E_DEFAULT;
inline constexpr hid_t kH5All = H5S_ALL;
inline hid_t native_double() { return H5T_NATIVE_DOUBLE; }
inline hid_t native_int() { return H5T_NATIVE_INT; }
inline hid_t native_llong() { return H5T_NATIVE_LLONG; }
inline hid_t ieee_f64le() { return H5T_IEEE_F64LE; }
inline hid_t c_s1() { return H5T_C_S1; }
inline hid_t file_access_class() { return H5P_FILE_ACCESS; }
inline hid_t file_create_class() { return H5P_FILE_CREATE; }
inline hid_t group_create_class() { return H5P_GROUP_CREATE; }
inline hid_t dataset_create_class() { return H5P_DATASET_CREATE; }
}  // namespace cdmp::io::hdf5_detail
#pragma GCC diagnostic pop

namespace cdmp::io::hdf5_detail {

/// A call of libhdf5 failed; what() is the detail HDF5's C++ API gave for it.
class Hdf5Failure : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// An identifier of libhdf5 owned here, closed with `close` by the destructor.
class Id {
 public:
  using Close = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Close close) : id_(id), close_(close) {}
  Id(Id&& other) noexcept : id_(std::exchange(other.id_, -1)), close_(other.close_) {}
  Id& operator=(Id&& other) noexcept {
    std::swap(id_, other.id_);
    std::swap(close_, other.close_);
    return *this;
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() { reset(); }
  hid_t get() const { return id_; }
  /// Closes the identifier now; returns libhdf5's status (negative: the close failed).
  herr_t reset() {
    const herr_t status = id_ >= 0 ? close_(id_) : 0;
    id_ = -1;
    return status;
  }

 private:
  hid_t id_ = -1;
  Close close_ = nullptr;
};

/// `id`, owned, or Hdf5Failure(detail) when the call that gave it failed.
inline Id checked(hid_t id, Id::Close close, const char* detail) {
  if (id < 0) throw Hdf5Failure(detail);
  return Id(id, close);
}
/// Throws Hdf5Failure(detail) when a call's status says it failed.
inline void check(herr_t status, const char* detail) {
  if (status < 0) throw Hdf5Failure(detail);
}

/// A new property list of `list_class` (H5P_FILE_ACCESS, ...).
inline Id property_list(hid_t list_class) {
  return checked(H5Pcreate(list_class), H5Pclose, "H5Pcreate failed");
}
inline Id open_group(hid_t location, const char* name) {
  return checked(H5Gopen2(location, name, kH5DefaultList), H5Gclose, "H5Gopen2 failed");
}
inline Id open_dataset(hid_t location, const char* name) {
  return checked(H5Dopen2(location, name, kH5DefaultList), H5Dclose, "H5Dopen2 failed");
}
inline Id attribute_space(hid_t attribute) {
  return checked(H5Aget_space(attribute), H5Sclose, "H5Aget_space failed");
}
inline Id dataset_space(hid_t dataset) {
  return checked(H5Dget_space(dataset), H5Sclose, "H5Dget_space failed");
}

/// The kind of the object `name` in `location`: a group, a dataset or a named datatype.
inline H5O_type_t child_type(hid_t location, const char* name) {
  H5O_info_t info;
  check(H5Oget_info_by_name2(location, name, &info, H5O_INFO_BASIC, kH5DefaultList),
        "H5Oget_info_by_name failed");
  if (info.type != H5O_TYPE_GROUP && info.type != H5O_TYPE_DATASET &&
      info.type != H5O_TYPE_NAMED_DATATYPE) {
    throw Hdf5Failure("Unknown type of object");
  }
  return info.type;
}

/// Whether `location` has a link `name` (H5Lexists), or an attribute `name` (H5Aexists).
inline bool link_exists(hid_t location, const char* name) {
  const htri_t exists = H5Lexists(location, name, kH5DefaultList);
  check(exists, "H5Lexists failed");
  return exists > 0;
}
inline bool attribute_exists(hid_t location, const char* name) {
  const htri_t exists = H5Aexists(location, name);
  check(exists, "H5Aexists failed");
  return exists > 0;
}

/// The number of attributes of an object, and its attribute `index` in creation order.
inline int attribute_count(hid_t object) {
  H5O_info_t info;
  check(H5Oget_info2(object, &info, H5O_INFO_NUM_ATTRS), "H5Oget_info failed");
  return static_cast<int>(info.num_attrs);
}
inline Id open_attribute(hid_t object, unsigned index) {
  const hid_t id = H5Aopen_by_idx(object, ".", H5_INDEX_CRT_ORDER, H5_ITER_INC, index,
                                  kH5DefaultList, kH5DefaultList);
  if (id <= 0) throw Hdf5Failure("H5Aopen_by_idx failed");
  return Id(id, H5Aclose);
}
inline std::string attribute_name(hid_t attribute) {
  const ssize_t size = H5Aget_name(attribute, 0, nullptr);
  if (size < 0) throw Hdf5Failure("H5Aget_name failed");
  if (size == 0) throw Hdf5Failure("Attribute must have a name, name length is 0");
  std::string name(static_cast<std::size_t>(size) + 1, '\0');
  if (H5Aget_name(attribute, name.size(), name.data()) < 0) throw Hdf5Failure("H5Aget_name failed");
  name.resize(std::strlen(name.c_str()));
  return name;
}

/// The datatype of an attribute or a dataset, and its class.
inline Id attribute_type(hid_t attribute) {
  const hid_t id = H5Aget_type(attribute);
  if (id <= 0) throw Hdf5Failure("H5Aget_type failed");
  return Id(id, H5Tclose);
}
inline Id dataset_type(hid_t dataset) {
  const hid_t id = H5Dget_type(dataset);
  if (id <= 0) throw Hdf5Failure("H5Dget_type failed");
  return Id(id, H5Tclose);
}
inline H5T_class_t class_of(const Id& type) {
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class == H5T_NO_CLASS) throw Hdf5Failure("H5Tget_class returns H5T_NO_CLASS");
  return type_class;
}

/// The number of elements of a dataspace, and its dimensions.
inline hssize_t element_count(const Id& space) {
  const hssize_t count = H5Sget_simple_extent_npoints(space.get());
  if (count < 0) {
    throw Hdf5Failure(
        "H5Sget_simple_extent_npoints returns negative value for the number of elements in the "
        "dataspace");
  }
  return count;
}
inline std::vector<hsize_t> dims_of(const Id& space) {
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) {
    throw Hdf5Failure(
        "H5Sget_simple_extent_ndims returns negative value for dimensionality of the dataspace");
  }
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (!dims.empty() && H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr) < 0) {
    throw Hdf5Failure("H5Sget_simple_extent_dims returns negative number of dimensions");
  }
  return dims;
}

/// Turns HDF5's automatic error printing off, once.
inline void quiet_hdf5() {
  static const bool quiet = [] {
    H5Eset_auto2(kH5DefaultStack, nullptr, nullptr);
    return true;
  }();
  static_cast<void>(quiet);
}

// File image callbacks that hand HDF5 the caller's bytes instead of copies: the property list
// and the core driver would otherwise each copy the whole image (HDF5 User Guide, "File Image
// Operations"). The file is opened read-only, so HDF5 never writes to or resizes the buffer.
struct BorrowedImage {
  const std::string* bytes;
};
inline void* borrowed_malloc(std::size_t size, H5FD_file_image_op_t, void* udata) {
  const std::string& bytes = *static_cast<BorrowedImage*>(udata)->bytes;
  return size == bytes.size() ? const_cast<char*>(bytes.data()) : nullptr;
}
inline void* borrowed_memcpy(void* dest, const void* src, std::size_t size, H5FD_file_image_op_t,
                             void*) {
  if (dest != src) std::memcpy(dest, src, size);
  return dest;
}
inline void* borrowed_realloc(void*, std::size_t, H5FD_file_image_op_t, void*) { return nullptr; }
inline herr_t borrowed_free(void*, H5FD_file_image_op_t, void*) { return 0; }
inline void* borrowed_udata_copy(void* udata) { return udata; }
inline herr_t borrowed_udata_free(void*) { return 0; }

/// A name for an in-memory file that no other open file has: the core driver and HDF5's open-file
/// table go by name.
inline std::string image_name() {
  static std::atomic<unsigned long> counter{0};
  return fmt::format("cdmp-file-image-{}.h5", counter++);
}

/// Runs `body`; a failed call of libhdf5 becomes a DataError at `where`.
template <typename Body>
auto at(const std::string& where, Body&& body) -> decltype(body()) {
  try {
    return body();
  } catch (const Hdf5Failure& e) {
    const std::string detail = e.what();
    throw DataError(where,
                    fmt::format("cannot read HDF5 object{}{}", detail.empty() ? "" : ": ", detail));
  }
}

inline std::string shape_text(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "scalar";
  return fmt::format("({})", fmt::join(dims, " x "));
}

/// Opens member `name` of `group` as a dataset (H5O_TYPE_DATASET) or a group (H5O_TYPE_GROUP);
/// when it is not one, a DataError at `where` says what was expected. What the member is, is
/// only asked when the open fails (asking for every member cost 7 % of reading a 1000-demo file).
template <H5O_type_t kind>
Id open_member(hid_t group, const std::string& name, const std::string& where) {
  constexpr bool dataset = kind == H5O_TYPE_DATASET;
  try {
    return dataset ? open_dataset(group, name.c_str()) : open_group(group, name.c_str());
  } catch (const Hdf5Failure&) {
    const H5O_type_t type = at(where, [&] { return child_type(group, name.c_str()); });
    if (type != kind) {
      throw DataError(where,
                      dataset ? "expected a dataset" : "expected a group (one per demonstration)");
    }
    throw;
  }
}

/// Reads a float dataset of shape (T) (cols = 0) or (T x cols) into `out` (resized).
template <typename Matrix>
void read_doubles(hid_t group, const std::string& name, int cols, const std::string& where,
                  Matrix& out) {
  at(where, [&] {
    const Id dataset = open_member<H5O_TYPE_DATASET>(group, name, where);
    if (class_of(dataset_type(dataset.get())) != H5T_FLOAT) {
      throw DataError(where, "expected floating-point numbers");
    }
    const std::vector<hsize_t> dims = dims_of(dataset_space(dataset.get()));
    const bool ok =
        cols == 0 ? dims.size() == 1 : dims.size() == 2 && dims[1] == static_cast<hsize_t>(cols);
    if (!ok) {
      throw DataError(
          where, fmt::format("expected shape {}, found {}",
                             cols == 0 ? "(T)" : fmt::format("(T x {})", cols), shape_text(dims)));
    }
    out.resize(static_cast<Eigen::Index>(dims[0]), cols == 0 ? 1 : cols);
    if (dims[0] > 0) {
      check(H5Dread(dataset.get(), native_double(), kH5All, kH5All, kH5DefaultList, out.data()),
            "H5Dread failed");
    }
  });
}

/// A string attribute's value, read in its own datatype `type`: a fixed-length string up to its
/// first NUL, the first of variable-length ones (a null one is empty).
inline std::string read_string(hid_t attribute, hid_t type) {
  const htri_t variable = H5Tis_variable_str(type);
  check(variable, "H5Tis_variable_str failed");
  if (variable > 0) {
    // One pointer per element: an attribute of several strings is read whole, not past the end.
    const hid_t space = H5Aget_space(attribute);
    const hssize_t count = space >= 0 ? H5Sget_simple_extent_npoints(space) : 1;
    if (space >= 0) H5Sclose(space);
    std::vector<char*> strings(static_cast<std::size_t>(std::max<hssize_t>(count, 1)), nullptr);
    check(H5Aread(attribute, type, strings.data()), "H5Aread failed");
    std::string value = strings[0] ? strings[0] : "";
    for (char* string : strings) std::free(string);
    return value;
  }
  const Id native =
      checked(H5Tget_native_type(type, H5T_DIR_DEFAULT), H5Tclose, "H5Tget_native_type failed");
  const std::size_t type_size = H5Tget_size(native.get());
  if (type_size == 0) throw Hdf5Failure("H5Tget_size failed");
  const hssize_t count = H5Sget_simple_extent_npoints(attribute_space(attribute).get());
  if (count < 0) throw Hdf5Failure("H5Sget_simple_extent_npoints failed");
  const std::size_t size = type_size * static_cast<std::size_t>(count);
  if (size == 0) return "";
  std::string bytes(size + 1, '\0');
  check(H5Aread(attribute, type, bytes.data()), "H5Aread failed");
  bytes.resize(std::strlen(bytes.c_str()));
  return bytes;
}

inline std::string read_string_attribute(hid_t attribute, const std::string& where) {
  const Id type = attribute_type(attribute);
  if (class_of(type) != H5T_STRING) throw DataError(where, "expected a string");
  return read_string(attribute, type.get());
}

inline long long read_int_attribute(hid_t attribute, const std::string& where) {
  if (class_of(attribute_type(attribute)) != H5T_INTEGER ||
      element_count(attribute_space(attribute)) != 1) {
    throw DataError(where, "expected one integer");
  }
  long long value = 0;
  check(H5Aread(attribute, native_llong(), &value), "H5Aread failed");
  return value;
}

/// The names of the links in `group`, in creation order where the file tracks it (files written
/// here do), else in name order.
inline std::vector<std::string> link_names(hid_t group) {
  const hid_t gcpl = H5Gget_create_plist(group);
  unsigned order_flags = 0;
  const bool tracked = gcpl >= 0 && H5Pget_link_creation_order(gcpl, &order_flags) >= 0 &&
                       (order_flags & H5P_CRT_ORDER_INDEXED);
  if (gcpl >= 0) H5Pclose(gcpl);
  const H5_index_t index = tracked ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
  H5G_info_t info;
  check(H5Gget_info(group, &info), "failed");
  std::vector<std::string> names;
  for (hsize_t i = 0; i < info.nlinks; ++i) {
    const ssize_t size =
        H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, nullptr, 0, kH5DefaultList);
    if (size < 0) throw Hdf5Failure("failed");
    std::string name(static_cast<std::size_t>(size) + 1, '\0');
    H5Lget_name_by_idx(group, ".", index, H5_ITER_INC, i, name.data(), name.size(), kH5DefaultList);
    name.resize(static_cast<std::size_t>(size));
    names.push_back(std::move(name));
  }
  return names;
}

/// The HDF5 file whose whole content is `bytes`, opened read-only in place through `borrowed`
/// (which must outlive the file and every object opened from it). Throws DataError naming `name`.
inline Id open_image(const std::string& bytes, BorrowedImage& borrowed, const std::string& name) {
  quiet_hdf5();
  if (bytes.empty()) throw DataError(name, "not a readable HDF5 file (empty)");
  borrowed.bytes = &bytes;
  try {
    const Id fapl = property_list(file_access_class());
    H5FD_file_image_callbacks_t callbacks = {
        borrowed_malloc,     borrowed_memcpy,     borrowed_realloc, borrowed_free,
        borrowed_udata_copy, borrowed_udata_free, &borrowed};
    if (H5Pset_fapl_core(fapl.get(), 64 * 1024, false) < 0 ||
        H5Pset_file_image_callbacks(fapl.get(), &callbacks) < 0 ||
        H5Pset_file_image(fapl.get(), const_cast<char*>(bytes.data()), bytes.size()) < 0) {
      throw IoError("cannot set up the HDF5 in-memory driver");
    }
    return checked(H5Fopen(image_name().c_str(), H5F_ACC_RDONLY, fapl.get()), H5Fclose,
                   "H5Fopen failed");
  } catch (const Hdf5Failure&) {
    throw DataError(name, "not a readable HDF5 file (truncated or corrupted?)");
  }
}

/// Whether an open file is a robomimic dataset: a group /data and no root attribute format
/// (src/io/robomimic.cpp).
bool is_robomimic_root(hid_t file);
/// The demos of an open robomimic dataset, each handed to `sink` (src/io/robomimic.cpp).
void read_robomimic_open(hid_t file, const std::string& name, const ReadOptions& options,
                         const DemoSink& sink);

}  // namespace cdmp::io::hdf5_detail
