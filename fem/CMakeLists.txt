# greenbody_fem: axisymmetric finite-strain elastoplastic FE of the granule
# contact, on deal.II with PETSc linear algebra.
find_package(deal.II 9.4 REQUIRED HINTS ${DEAL_II_DIR} /usr/share/cmake/deal.II)

# deal_ii_setup_target() uses the plain target_link_libraries() signature,
# which CMake refuses to mix with the keyword signature used here. This is the
# same setup with keywords, PUBLIC so that every consumer of greenbody_fem
# (tests, calibrate) gets deal.II's includes, flags and libraries.
if(NOT DEAL_II_TARGET_CONFIG_INCLUDED)
  include(${DEAL_II_TARGET_CONFIG})
  set(DEAL_II_TARGET_CONFIG_INCLUDED TRUE)
endif()
function(greenbody_setup_dealii target scope)
  set(_build RELEASE)
  if(CMAKE_BUILD_TYPE STREQUAL "Debug" AND DEAL_II_BUILD_TYPE MATCHES "Debug")
    set(_build DEBUG)
  endif()
  target_include_directories(${target} SYSTEM ${scope} ${DEAL_II_INCLUDE_DIRS})
  set(_flags "${DEAL_II_CXX_FLAGS} ${DEAL_II_CXX_FLAGS_${_build}}")
  separate_arguments(_flags)
  target_compile_options(${target} ${scope} $<$<COMPILE_LANGUAGE:CXX>:${_flags}>)
  target_compile_definitions(${target} ${scope} ${DEAL_II_USER_DEFINITIONS} ${DEAL_II_USER_DEFINITIONS_${_build}})
  target_link_libraries(${target} ${scope} ${DEAL_II_TARGET_${_build}})
  set_property(TARGET ${target} APPEND_STRING PROPERTY
    LINK_FLAGS " ${DEAL_II_LINKER_FLAGS} ${DEAL_II_LINKER_FLAGS_${_build}}")
endfunction()

file(GLOB_RECURSE fem_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER fem_sources EXCLUDE REGEX ".*/main\\.cpp$")
add_library(greenbody_fem STATIC ${fem_sources})
target_include_directories(greenbody_fem PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(greenbody_fem PUBLIC greenbody_common PRIVATE greenbody_warnings)
greenbody_setup_dealii(greenbody_fem PUBLIC)

add_executable(greenbody-fem main.cpp)
target_link_libraries(greenbody-fem PRIVATE greenbody_fem greenbody_warnings)
