#include "common/hdf5.h"

#include <cstring>
#include <stdexcept>
#include <type_traits>

#include "common/errors.h"

namespace greenbody::h5 {

// ---------------------------------------------------------------- Handle

Handle::Handle(Handle&& other) noexcept
    : id_(std::exchange(other.id_, H5I_INVALID_HID)), close_(other.close_) {}

Handle& Handle::operator=(Handle&& other) noexcept {
  if (this != &other) {
    reset();
    id_ = std::exchange(other.id_, H5I_INVALID_HID);
    close_ = other.close_;
  }
  return *this;
}

bool Handle::reset() noexcept {
  if (id_ < 0 || close_ == nullptr) return true;
  const herr_t status = close_(std::exchange(id_, H5I_INVALID_HID));
  return status >= 0;
}

namespace {

// ---------------------------------------------------------------- errors

[[noreturn]] void raise(const FileContext& file, const std::string& path, const std::string& what) {
  std::string message = file.label + ": " + (path.empty() ? "" : path + ": ") + what;
  if (file.access == Access::read) throw io::InputError(message);
  throw io::OutputError(message);
}

// " (HDF5: <innermost message>)" from the error stack of the call that just
// failed, then clears the stack; "" if HDF5 recorded nothing. The innermost
// entry is the specific one ("file signature not found"); the outer ones only
// repeat which API call failed.
std::string hdf5_detail() {
  std::string detail;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned n, const H5E_error2_t* error, void* out) -> herr_t {
        if (n == 0 && error->desc != nullptr) *static_cast<std::string*>(out) = error->desc;
        return 0;
      },
      &detail);
  H5Eclear2(H5E_DEFAULT);
  return detail.empty() ? "" : " (HDF5: " + detail + ")";
}

// The object a failure is about; prefix says which part ("attribute units: ").
struct Where {
  const FileContext& file;
  std::string path;
  std::string prefix;

  [[noreturn]] void fail(const std::string& what) const { raise(file, path, prefix + what); }
  // HDF5 calls report failure with a negative hid_t / herr_t / htri_t / count.
  template <class R>
  R check(R result, const std::string& what) const {
    if (result < 0) fail(what + hdf5_detail());
    return result;
  }
};

// We report errors ourselves; HDF5 would otherwise print its whole stack to
// stderr on every failed call, including the expected ones (H5Lexists probes).
void silence_hdf5_error_printing() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

// ---------------------------------------------------------------- types

Handle copy_type(hid_t type) { return Handle(H5Tcopy(type), H5Tclose); }

Handle utf8_string_type() {
  Handle type = copy_type(H5T_C_S1);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

// How a C++ element type is stored in the file and seen in memory.
template <class T>
struct Stored;
template <>
struct Stored<double> {
  static Handle file_type() { return copy_type(H5T_IEEE_F64LE); }
  static Handle memory_type() { return copy_type(H5T_NATIVE_DOUBLE); }
};
template <>
struct Stored<int> {
  static Handle file_type() { return copy_type(H5T_STD_I32LE); }
  static Handle memory_type() { return copy_type(H5T_NATIVE_INT); }
};
template <>
struct Stored<std::string> {
  static Handle file_type() { return utf8_string_type(); }
  static Handle memory_type() { return utf8_string_type(); }
};

std::string class_name(H5T_class_t c) {
  switch (c) {
    case H5T_INTEGER: return "integers";
    case H5T_FLOAT: return "floating-point numbers";
    case H5T_STRING: return "strings";
    default: return "data of another HDF5 type class";
  }
}

// Link names as UTF-8: run names come from case files, which are UTF-8.
Handle utf8_link_creation() {
  Handle list(H5Pcreate(H5P_LINK_CREATE), H5Pclose);
  H5Pset_char_encoding(list.get(), H5T_CSET_UTF8);
  return list;
}

// ---------------------------------------------------------------- whole-object I/O

// Attributes and datasets are both read and written whole; only the calls differ.
struct Target {
  hid_t id;
  bool is_attribute;

  Handle type() const { return Handle(is_attribute ? H5Aget_type(id) : H5Dget_type(id), H5Tclose); }
  Handle space() const { return Handle(is_attribute ? H5Aget_space(id) : H5Dget_space(id), H5Sclose); }
  herr_t read(hid_t memory_type, void* buffer) const {
    return is_attribute ? H5Aread(id, memory_type, buffer)
                        : H5Dread(id, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  }
  herr_t write(hid_t memory_type, const void* buffer) const {
    return is_attribute ? H5Awrite(id, memory_type, buffer)
                        : H5Dwrite(id, memory_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer);
  }
};

std::size_t element_count(const Target& target, const Where& where) {
  const Handle space = target.space();
  where.check(space.get(), "cannot get dataspace");
  return static_cast<std::size_t>(
      where.check(H5Sget_simple_extent_npoints(space.get()), "cannot get number of elements"));
}

H5T_class_t type_class(const Target& target, const Where& where) {
  const Handle type = target.type();
  where.check(type.get(), "cannot get datatype");
  return where.check(H5Tget_class(type.get()), "cannot get datatype class");
}

// Numbers are converted by HDF5 into T; integers are accepted where doubles
// are expected (a writer may store 3 for 3.0), floats never silently as ints.
template <class T>
std::vector<T> read_numbers(const Target& target, const Where& where) {
  const H5T_class_t found = type_class(target, where);
  constexpr bool floating = std::is_floating_point_v<T>;
  if (found != H5T_INTEGER && !(floating && found == H5T_FLOAT))
    where.fail("holds " + class_name(found) + ", expected " + (floating ? "numbers" : "integers"));
  std::vector<T> values(element_count(target, where));
  if (!values.empty())
    where.check(target.read(Stored<T>::memory_type().get(), values.data()), "cannot read");
  return values;
}

std::vector<std::string> read_strings(const Target& target, const Where& where) {
  if (const H5T_class_t found = type_class(target, where); found != H5T_STRING)
    where.fail("holds " + class_name(found) + ", expected strings");
  const std::size_t n = element_count(target, where);
  std::vector<std::string> strings;
  if (n == 0) return strings;
  strings.reserve(n);
  const Handle file_type = target.type();

  if (where.check(H5Tis_variable_str(file_type.get()), "cannot inspect string type") > 0) {
    Handle memory_type = utf8_string_type();
    H5Tset_cset(memory_type.get(), H5Tget_cset(file_type.get()));  // no charset conversion
    std::vector<char*> buffer(n, nullptr);
    where.check(target.read(memory_type.get(), buffer.data()), "cannot read");
    for (const char* s : buffer) strings.emplace_back(s != nullptr ? s : "");
    const Handle space = target.space();
    H5Dvlen_reclaim(memory_type.get(), space.get(), H5P_DEFAULT, buffer.data());
  } else {
    // Fixed length: read the raw bytes, cut at the first NUL, drop space padding.
    const std::size_t size = H5Tget_size(file_type.get());
    std::vector<char> buffer(n * size);
    where.check(target.read(file_type.get(), buffer.data()), "cannot read");
    const bool space_padded = H5Tget_strpad(file_type.get()) == H5T_STR_SPACEPAD;
    for (std::size_t i = 0; i < n; ++i) {
      const char* s = buffer.data() + i * size;
      std::string& out = strings.emplace_back(s, strnlen(s, size));
      if (space_padded) out.erase(out.find_last_not_of(' ') + 1);
    }
  }
  return strings;
}

template <class T>
std::vector<T> read_all(const Target& target, const Where& where) {
  if constexpr (std::is_same_v<T, std::string>)
    return read_strings(target, where);
  else
    return read_numbers<T>(target, where);
}

template <class T>
void write_all(const Target& target, const std::vector<T>& data, const Where& where) {
  if (data.empty()) return;  // nothing to transfer; HDF5 wants no buffer then
  const Handle memory_type = Stored<T>::memory_type();
  herr_t status;
  if constexpr (std::is_same_v<T, std::string>) {
    std::vector<const char*> pointers;  // variable-length strings are written as char*
    pointers.reserve(data.size());
    for (const std::string& s : data) pointers.push_back(s.c_str());
    status = target.write(memory_type.get(), pointers.data());
  } else {
    status = target.write(memory_type.get(), data.data());
  }
  where.check(status, "cannot write");
}

template <class T>
void write_scalar_attribute(hid_t owner, const std::string& name, const T& value, const Where& where) {
  // Replace rather than fail, so editing a file (and the tests) can overwrite.
  if (where.check(H5Aexists(owner, name.c_str()), "cannot look up") > 0)
    where.check(H5Adelete(owner, name.c_str()), "cannot replace");
  const Handle type = Stored<T>::file_type();
  const Handle space(where.check(H5Screate(H5S_SCALAR), "cannot create dataspace"), H5Sclose);
  const Handle attribute(where.check(H5Acreate2(owner, name.c_str(), type.get(), space.get(),
                                                H5P_DEFAULT, H5P_DEFAULT),
                                     "cannot create"),
                         H5Aclose);
  write_all(Target{attribute.get(), true}, std::vector<T>{value}, where);
}

// Opens child `name` of `owner`, which must be an object of the given kind.
Handle open_child(hid_t owner, const std::string& name, H5I_type_t kind, const Where& where) {
  const std::string wanted = kind == H5I_GROUP ? "group" : "dataset";
  if (where.check(H5Lexists(owner, name.c_str(), H5P_DEFAULT), "cannot look up") == 0)
    where.fail("missing " + wanted);
  const hid_t id = where.check(H5Oopen(owner, name.c_str(), H5P_DEFAULT), "cannot open " + wanted);
  const H5I_type_t found = H5Iget_type(id);
  Handle handle(id, found == H5I_GROUP ? H5Gclose : found == H5I_DATASET ? H5Dclose : H5Oclose);
  if (found != kind)
    where.fail("is a " + std::string(found == H5I_GROUP ? "group" : "dataset or named type") +
               ", expected a " + wanted);
  return handle;
}

}  // namespace

// ---------------------------------------------------------------- Object

void Object::fail(const std::string& what) const { raise(*context_, path_, what); }

std::string Object::child_path(const std::string& name) const {
  if (name.empty() || name == "." || name.find('/') != std::string::npos)
    fail("invalid name '" + name + "' for a child object (one link name, without '/')");
  return (path_ == "/" ? "/" : path_ + "/") + name;
}

bool Object::has_attribute(const std::string& name) const {
  const Where where{*context_, path_, "attribute " + name + ": "};
  return where.check(H5Aexists(id(), name.c_str()), "cannot look up") > 0;
}

void Object::set_attribute(const std::string& name, double value) const {
  write_scalar_attribute(id(), name, value, Where{*context_, path_, "attribute " + name + ": "});
}
void Object::set_attribute(const std::string& name, int value) const {
  write_scalar_attribute(id(), name, value, Where{*context_, path_, "attribute " + name + ": "});
}
void Object::set_attribute(const std::string& name, const std::string& value) const {
  write_scalar_attribute(id(), name, value, Where{*context_, path_, "attribute " + name + ": "});
}

template <class T>
T Object::attribute(const std::string& name) const {
  const Where where{*context_, path_, "attribute " + name + ": "};
  if (!has_attribute(name)) where.fail("missing");
  const Handle attribute(where.check(H5Aopen(id(), name.c_str(), H5P_DEFAULT), "cannot open"),
                         H5Aclose);
  std::vector<T> values = read_all<T>(Target{attribute.get(), true}, where);
  if (values.size() != 1)
    where.fail("holds " + std::to_string(values.size()) + " values, expected a single one");
  return std::move(values.front());
}
template double Object::attribute<double>(const std::string&) const;
template int Object::attribute<int>(const std::string&) const;
template std::string Object::attribute<std::string>(const std::string&) const;

// ---------------------------------------------------------------- Dataset

std::vector<hsize_t> Dataset::shape() const {
  const Where where{*context_, path_, ""};
  const Handle space(where.check(H5Dget_space(id()), "cannot get dataspace"), H5Sclose);
  const int rank = where.check(H5Sget_simple_extent_ndims(space.get()), "cannot get rank");
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  where.check(H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr), "cannot get shape");
  return dims;
}

template <class T>
std::vector<T> Dataset::read() const {
  return read_all<T>(Target{id(), false}, Where{*context_, path_, ""});
}
template std::vector<double> Dataset::read<double>() const;
template std::vector<int> Dataset::read<int>() const;
template std::vector<std::string> Dataset::read<std::string>() const;

// ---------------------------------------------------------------- Group

Group Group::create_group(const std::string& name) const {
  const Where where{*context_, child_path(name), ""};
  Handle group(where.check(H5Gcreate2(id(), name.c_str(), utf8_link_creation().get(), H5P_DEFAULT,
                                      H5P_DEFAULT),
                           "cannot create group"),
               H5Gclose);
  return Group(std::move(group), context_, where.path);
}

Group Group::open_group(const std::string& name) const {
  const Where where{*context_, child_path(name), ""};
  return Group(open_child(id(), name, H5I_GROUP, where), context_, where.path);
}

Dataset Group::open_dataset(const std::string& name) const {
  const Where where{*context_, child_path(name), ""};
  return Dataset(open_child(id(), name, H5I_DATASET, where), context_, where.path);
}

bool Group::exists(const std::string& name) const {
  const Where where{*context_, child_path(name), ""};
  return where.check(H5Lexists(id(), name.c_str(), H5P_DEFAULT), "cannot look up") > 0;
}

std::vector<std::string> Group::children() const {
  std::vector<std::string> names;
  const Where where{*context_, path_, ""};
  where.check(H5Literate(
                  id(), H5_INDEX_NAME, H5_ITER_INC, nullptr,
                  [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
                    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
                    return 0;
                  },
                  &names),
              "cannot list members");
  return names;
}

void Group::remove(const std::string& name) const {
  const Where where{*context_, child_path(name), ""};
  where.check(H5Ldelete(id(), name.c_str(), H5P_DEFAULT), "cannot remove");
}

template <class T>
Dataset Group::create_dataset(const std::string& name, const std::vector<T>& data,
                              std::vector<hsize_t> dims) const {
  const Where where{*context_, child_path(name), ""};
  if (dims.empty()) dims = {data.size()};
  hsize_t count = 1;
  for (const hsize_t d : dims) count *= d;
  if (dims.size() > 2 || count != data.size())
    throw std::invalid_argument("h5::Group::create_dataset: " + where.path + ": " +
                                std::to_string(data.size()) +
                                " values do not fill the requested 1-D/2-D shape");
  const Handle type = Stored<T>::file_type();
  const Handle space(where.check(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr),
                                 "cannot create dataspace"),
                     H5Sclose);
  Handle dataset(where.check(H5Dcreate2(id(), name.c_str(), type.get(), space.get(),
                                        utf8_link_creation().get(), H5P_DEFAULT, H5P_DEFAULT),
                             "cannot create dataset"),
                 H5Dclose);
  write_all(Target{dataset.get(), false}, data, where);
  return Dataset(std::move(dataset), context_, where.path);
}
template Dataset Group::create_dataset<double>(const std::string&, const std::vector<double>&,
                                               std::vector<hsize_t>) const;
template Dataset Group::create_dataset<int>(const std::string&, const std::vector<int>&,
                                            std::vector<hsize_t>) const;
template Dataset Group::create_dataset<std::string>(const std::string&,
                                                    const std::vector<std::string>&,
                                                    std::vector<hsize_t>) const;

// ---------------------------------------------------------------- File

File File::create(const std::filesystem::path& path, std::string label) {
  silence_hdf5_error_printing();
  auto context = std::make_shared<const FileContext>(
      FileContext{label.empty() ? path.string() : std::move(label), Access::write});
  const Where where{*context, "", ""};
  Handle file(where.check(H5Fcreate(path.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT),
                          "cannot create the file"),
              H5Fclose);
  return File(std::move(file), std::move(context));
}

File File::open_read(const std::filesystem::path& path, std::string label) {
  return open(path, std::move(label), Access::read);
}

File File::open_read_write(const std::filesystem::path& path, std::string label) {
  return open(path, std::move(label), Access::write);
}

File File::open(const std::filesystem::path& path, std::string label, Access access) {
  silence_hdf5_error_printing();
  auto context = std::make_shared<const FileContext>(
      FileContext{label.empty() ? path.string() : std::move(label), access});
  const Where where{*context, "", ""};
  // Tell the common mistakes apart before HDF5 lumps them into "unable to open".
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) where.fail("no such file");
  if (std::filesystem::is_directory(path, ec)) where.fail("is a directory, not an HDF5 file");
  if (where.check(H5Fis_hdf5(path.string().c_str()), "cannot read the file") == 0)
    where.fail("not an HDF5 file");
  const unsigned flags = access == Access::read ? H5F_ACC_RDONLY : H5F_ACC_RDWR;
  Handle file(where.check(H5Fopen(path.string().c_str(), flags, H5P_DEFAULT), "cannot open the file"),
              H5Fclose);
  return File(std::move(file), std::move(context));
}

void File::close() {
  if (!handle_.valid()) return;
  const ssize_t open_objects = H5Fget_obj_count(
      id(), H5F_OBJ_LOCAL | H5F_OBJ_DATASET | H5F_OBJ_GROUP | H5F_OBJ_DATATYPE | H5F_OBJ_ATTR);
  if (open_objects > 0)
    throw std::logic_error("h5::File::close(): " + file_label() + " still has " +
                           std::to_string(open_objects) + " open object(s)");
  if (!handle_.reset()) fail("cannot close the file (data may not have been written)" + hdf5_detail());
}

}  // namespace greenbody::h5
