#pragma once
// Files of a stage test: a scratch directory per test and a whole file read
// back as bytes (outputs are compared byte for byte).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace greenbody::dem::testing {

// <tmp>/greenbody_test_<suite>_<name>_<pid>, removed (not created: a stage
// creates its --out itself).
inline std::filesystem::path fresh_dir(const std::string& suite, const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("greenbody_test_" + suite + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  return dir;
}

inline std::string slurp(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace greenbody::dem::testing
