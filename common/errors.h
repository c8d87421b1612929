#pragma once
// Errors a user can act on. Every message names the file (and line/key or HDF5
// object where there is one) and says how to fix it; the tools' main() catch
// these, print what() and exit with a non-zero code (see common/cli.h).
#include <stdexcept>
#include <string>

namespace greenbody::io {

// Bad input: a case file, a CSV table, an HDF5 file, a command-line override.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// The file system refused (unwritable --out, disk full, rename failed).
class OutputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace greenbody::io
