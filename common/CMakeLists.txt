# greenbody_common: what all three tools share — strict TOML case files, the
# command line, atomic output files, CSV reading, the HDF5 RAII layer and the
# contact_law.h5 schema. No deal.II, no Ceres.
configure_file(version.h.in ${CMAKE_BINARY_DIR}/generated/common/version.h @ONLY)
add_library(greenbody_common STATIC
  atomic_file.cpp
  case_file.cpp
  cli.cpp
  csv.cpp
  hdf5.cpp
  json.cpp
  law_file.cpp
  sha256.cpp
)
target_include_directories(greenbody_common PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(greenbody_common
  PUBLIC greenbody_hdf5 tomlplusplus::tomlplusplus CLI11::CLI11
  PRIVATE greenbody_warnings)
