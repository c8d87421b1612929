# greenbody_dem: the contact law (the one implementation both calibrate and the
# DEM use), the law tester, and the DEM engine. Must never see deal.II.
file(GLOB_RECURSE dem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER dem_sources EXCLUDE REGEX ".*/main\\.cpp$")
list(FILTER dem_sources EXCLUDE REGEX ".*/engine/kernels/.*")
add_library(greenbody_dem STATIC ${dem_sources})
target_include_directories(greenbody_dem PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(greenbody_dem
  PUBLIC greenbody_common Eigen3::Eigen OpenMP::OpenMP_CXX
  PRIVATE greenbody_warnings)

add_executable(greenbody-dem main.cpp)
target_link_libraries(greenbody-dem PRIVATE greenbody_dem greenbody_warnings)

# Enforce the module boundary: dem must build without deal.II. Fail the
# configure step if anything in dem/ includes a deal.II header, and check at
# build time that no deal.II library reached the link line.
file(GLOB_RECURSE dem_all_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.h ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(f ${dem_all_files})
  file(STRINGS ${f} bad REGEX "#[ \t]*include[ \t]*[<\"]deal\\.II/")
  if(bad)
    message(FATAL_ERROR "dem/ must not include deal.II headers: ${f}: ${bad}")
  endif()
endforeach()
add_custom_command(TARGET greenbody-dem POST_BUILD
  COMMAND ${CMAKE_COMMAND} -DBINARY=$<TARGET_FILE:greenbody-dem> -P ${CMAKE_SOURCE_DIR}/cmake/check_no_dealii.cmake
  VERBATIM)

# The batch kernels (engine/kernels/, engine/lanes.h): each file compiled
# once per vector width with that width's ISA, GB_LANES = 8 (AVX-512F and
# DQ), 4 (AVX2) and 2 (the baseline's SSE2); the engine picks one at run time
# (pair_batch.h). sqrt on vectors without errno calls, and no fused
# multiply-add on any width: the scalar law's roundings.
file(GLOB dem_kernels CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/engine/kernels/*.cpp)
foreach(lanes 2 4 8)
  add_library(greenbody_dem_lanes${lanes} OBJECT ${dem_kernels})
  target_include_directories(greenbody_dem_lanes${lanes} PRIVATE ${CMAKE_SOURCE_DIR})
  target_link_libraries(greenbody_dem_lanes${lanes} PRIVATE greenbody_warnings)
  target_compile_definitions(greenbody_dem_lanes${lanes} PRIVATE GB_LANES=${lanes})
  target_compile_options(greenbody_dem_lanes${lanes} PRIVATE -fno-math-errno -ffp-contract=off)
  target_sources(greenbody_dem PRIVATE $<TARGET_OBJECTS:greenbody_dem_lanes${lanes}>)
endforeach()
target_compile_options(greenbody_dem_lanes8 PRIVATE -mavx512f -mavx512dq)
target_compile_options(greenbody_dem_lanes4 PRIVATE -mavx2)
