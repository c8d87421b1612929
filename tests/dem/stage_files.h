#pragma once
// Files of a stage test: a scratch directory per test and a whole file read
// back as bytes (outputs are compared byte for byte).
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "common/law_file.h"
#include "dem/law/contact_law.h"
#include "dem/law/sampling.h"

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

// A tabulated law file sampled from `preset` at `points_per_decade`, with one
// placeholder parameter (E = 1 GPa, no error) and no /fracture.
inline io::LawFile sampled_law_file(const ContactLaw& preset, double radius, int points_per_decade) {
  io::LawFile file;
  file.law_family = "tabulated";
  TableGrid grid;
  grid.points_per_decade = points_per_decade;
  file.tables = sample_tables(preset, radius, natural_reference_stress(preset), grid);
  file.parameters.names = {"youngs_modulus_Pa"};
  file.parameters.units = {"Pa"};
  file.parameters.values = {1e9};
  file.parameters.standard_errors = {0.0};
  file.parameters.covariance = {0.0};
  return file;
}

}  // namespace greenbody::dem::testing
