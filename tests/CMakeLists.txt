# One GoogleTest executable per module; each test file is tests/<module>/test_*.cpp.
include(GoogleTest)

function(greenbody_add_test_suite module)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/test_*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(tests_${module} ${sources})
  target_link_libraries(tests_${module} PRIVATE ${ARGN} GTest::gtest_main greenbody_warnings)
  target_include_directories(tests_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(tests_${module} PRIVATE
    GREENBODY_SOURCE_DIR="${CMAKE_SOURCE_DIR}" GREENBODY_BINARY_DIR="${CMAKE_BINARY_DIR}")
  gtest_discover_tests(tests_${module} WORKING_DIRECTORY ${CMAKE_BINARY_DIR}
                       PROPERTIES LABELS ${module} DISCOVERY_TIMEOUT 60)
endfunction()

greenbody_add_test_suite(common greenbody_common)
greenbody_add_test_suite(dem greenbody_dem)
if(TARGET greenbody_fem)
  greenbody_add_test_suite(fem greenbody_fem)
endif()
if(TARGET greenbody_calibrate)
  greenbody_add_test_suite(calibrate greenbody_calibrate)
endif()
if(TARGET greenbody_pipeline)
  greenbody_add_test_suite(pipeline greenbody_pipeline)
endif()

# Command-line tests (exit codes, messages on bad input): tests/cli/*.cmake
file(GLOB cli_test_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cmake)
foreach(f ${cli_test_files})
  include(${f})
endforeach()
