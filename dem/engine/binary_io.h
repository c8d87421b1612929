#pragma once
// Raw binary state files (checkpoints): doubles and integers written as their
// bytes, so a value read back is the value written, bit for bit (what an exact
// restart needs). The files are for the machine and build that wrote them; a
// magic word and a format version guard against reading anything else.
#include <cstdint>
#include <cstring>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>
#include <vector>

#include "common/errors.h"
#include "dem/law/contact.h"

namespace greenbody::dem::binary {

class Writer {
 public:
  explicit Writer(std::ostream& out) : out_(out) {}
  template <class T>
  void put(const T& x) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    out_.write(reinterpret_cast<const char*>(&x), sizeof(T));
  }
  void put(const Vec3& v) {
    for (int k = 0; k < 3; ++k) put(v[k]);
  }
  void put(const std::string& s) {
    put(static_cast<std::uint64_t>(s.size()));
    out_.write(s.data(), static_cast<std::streamsize>(s.size()));
  }
  template <class T>
  void put(const std::vector<T>& v) {
    put(static_cast<std::uint64_t>(v.size()));
    for (const T& x : v) put(x);
  }

 private:
  std::ostream& out_;
};

class Reader {
 public:
  // `name` (the file) goes into the message of a truncated or foreign file.
  Reader(std::istream& in, std::string name) : in_(in), name_(std::move(name)) {}
  template <class T>
  void get(T& x) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    in_.read(reinterpret_cast<char*>(&x), sizeof(T));
    if (!in_) fail("ends early");
  }
  void get(Vec3& v) {
    for (int k = 0; k < 3; ++k) get(v[k]);
  }
  void get(std::string& s) {
    const std::uint64_t n = size(std::uint64_t(1) << 36);
    s.resize(n);
    in_.read(s.data(), static_cast<std::streamsize>(n));
    if (!in_) fail("ends early");
  }
  template <class T>
  void get(std::vector<T>& v) {
    v.resize(size(std::uint64_t(1) << 36));
    for (T& x : v) get(x);
  }
  template <class T>
  T get() {
    T x{};
    get(x);
    return x;
  }
  [[noreturn]] void fail(const std::string& what) const {
    throw io::InputError(name_ + ": " + what + " (not a complete checkpoint of this greenbody-dem version; "
                                               "rerun the command that wrote it)");
  }

 private:
  std::uint64_t size(std::uint64_t limit) {
    const auto n = get<std::uint64_t>();
    if (n > limit) fail("holds an implausible array size");
    return n;
  }
  std::istream& in_;
  std::string name_;
};

}  // namespace greenbody::dem::binary
