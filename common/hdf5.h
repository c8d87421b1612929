#pragma once
// A small RAII layer over the HDF5 C API: only what contact_law.h5 needs.
//
// - Every hid_t is owned by a move-only Handle that closes it with the matching
//   H5?close, so no early return or exception leaks an open object (and with it
//   an open file that could not be renamed or re-read).
// - Failures become exceptions whose message names the file and the object,
//       "contact_law.h5: /tables/loading_force: cannot read dataset (HDF5: ...)",
//   thrown as io::InputError when the file was opened for reading and as
//   io::OutputError when it is being written, so the tools report them like any
//   other bad input or refused output. HDF5's own dump of its error stack to
//   stderr is switched off; its innermost message is appended to ours instead.
// - Numbers are stored as little-endian IEEE doubles and 32-bit integers,
//   strings as variable-length UTF-8. 2-D datasets are row-major (C order, as
//   HDF5 itself). Readers also accept fixed-length strings (h5py, MATLAB).
//
// The HDF5 build we link (openmpi flavour) is not thread-safe: use this layer
// from one thread at a time.
#include <hdf5.h>

#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace greenbody::h5 {

// Owns one HDF5 identifier and closes it with the function given (H5Fclose,
// H5Gclose, H5Dclose, H5Sclose, H5Tclose, H5Aclose, H5Pclose).
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() noexcept = default;
  Handle(hid_t id, Closer close) noexcept : id_(id), close_(close) {}
  Handle(Handle&& other) noexcept;
  Handle& operator=(Handle&& other) noexcept;
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  ~Handle() { reset(); }

  hid_t get() const noexcept { return id_; }
  bool valid() const noexcept { return id_ >= 0; }
  // Closes now. Returns false if HDF5 reported an error (a destructor cannot
  // report it; File::close() does).
  bool reset() noexcept;

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer close_ = nullptr;
};

// How a file was opened; decides which exception a failure becomes.
enum class Access { read, write };

// Shared by all objects of one file: the name used in messages and the access.
struct FileContext {
  std::string label;
  Access access;
};

// Anything that can carry attributes: a file's root group, a group, a dataset.
class Object {
 public:
  hid_t id() const noexcept { return handle_.get(); }
  const std::string& path() const noexcept { return path_; }  // e.g. "/tables/h_over_R"
  const std::string& file_label() const noexcept { return context_->label; }

  // Throws io::InputError (file opened for reading) or io::OutputError (file
  // being written) with the message "<file>: <path>: <what>". Public so that
  // validation code reports its findings in the same form.
  [[noreturn]] void fail(const std::string& what) const;

  bool has_attribute(const std::string& name) const;
  // Scalar attributes; an existing attribute of that name is replaced.
  void set_attribute(const std::string& name, double value) const;
  void set_attribute(const std::string& name, int value) const;
  void set_attribute(const std::string& name, const std::string& value) const;
  // T = double, int or std::string. Fails if the attribute is missing, is not
  // a single value, or cannot be converted to T (e.g. a string read as int).
  template <class T>
  T attribute(const std::string& name) const;

 protected:
  Object(Handle handle, std::shared_ptr<const FileContext> context, std::string path)
      : handle_(std::move(handle)), context_(std::move(context)), path_(std::move(path)) {}
  std::string child_path(const std::string& name) const;  // checks that name is one link name

  Handle handle_;
  std::shared_ptr<const FileContext> context_;
  std::string path_;
};

class Dataset : public Object {
 public:
  // Extent per dimension: {n} for 1-D, {rows, cols} for 2-D, {} for a scalar.
  std::vector<hsize_t> shape() const;
  // All elements, row-major. T = double (from any integer or floating type),
  // int (from an integer type) or std::string (variable or fixed length).
  template <class T>
  std::vector<T> read() const;

 private:
  friend class Group;
  Dataset(Handle handle, std::shared_ptr<const FileContext> context, std::string path)
      : Object(std::move(handle), std::move(context), std::move(path)) {}
};

class Group : public Object {
 public:
  // Names are single link names (no '/'): the layer only walks one level.
  Group create_group(const std::string& name) const;
  Group open_group(const std::string& name) const;    // fails with "missing group" if absent
  Dataset open_dataset(const std::string& name) const;  // fails with "missing dataset" if absent
  bool exists(const std::string& name) const;         // a group or dataset of that name
  std::vector<std::string> children() const;          // link names, in byte order
  void remove(const std::string& name) const;         // unlink a child

  // Creates and writes a dataset of T = double, int or std::string. dims is
  // {} (1-D of data.size()), {n} or {rows, cols} with data row-major; a
  // mismatch between dims and data.size() is a programming error
  // (std::invalid_argument).
  template <class T>
  Dataset create_dataset(const std::string& name, const std::vector<T>& data,
                         std::vector<hsize_t> dims = {}) const;

 protected:
  Group(Handle handle, std::shared_ptr<const FileContext> context, std::string path)
      : Object(std::move(handle), std::move(context), std::move(path)) {}
};

// A file, seen as its root group "/". Closing happens in the destructor, or
// explicitly with close() where a failed flush must be reported.
class File : public Group {
 public:
  // label is the file name used in error messages (default: path); a writer
  // that works on a temporary file passes the name the user will see.
  static File create(const std::filesystem::path& path, std::string label = {});  // truncates
  static File open_read(const std::filesystem::path& path, std::string label = {});
  static File open_read_write(const std::filesystem::path& path, std::string label = {});

  // Flushes and closes, failing if that does not succeed. All groups and
  // datasets of the file must be closed (destroyed) first, else HDF5 would keep
  // the file open behind our back; that is a programming error (std::logic_error).
  void close();

 private:
  File(Handle handle, std::shared_ptr<const FileContext> context)
      : Group(std::move(handle), std::move(context), "/") {}
  static File open(const std::filesystem::path& path, std::string label, Access access);
};

}  // namespace greenbody::h5
