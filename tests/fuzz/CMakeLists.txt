# Coverage-guided fuzzing (libFuzzer, clang) of every reader: case files (TOML
# + --set), CSV tables, contact_law.h5. Built with -DGREENBODY_FUZZ=ON in a clang
# build (make fuzz); each target runs for GREENBODY_FUZZ_SECONDS as a ctest test
# labelled `fuzz`, starting from the seeds here and the malformed-input corpus.
set(GREENBODY_FUZZ_SECONDS 30 CACHE STRING "Seconds each fuzz target runs under ctest")

function(greenbody_fuzz_target name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  string(REPLACE "fuzz_" "" short ${name})
  set(corpus ${CMAKE_BINARY_DIR}/fuzz-corpus/${short})
  set(seeds ${CMAKE_CURRENT_SOURCE_DIR}/seeds/${short})
  # A crash, leak, sanitizer report or timeout fails the test; the fuzzer
  # writes the reproducer into the working directory.
  add_test(NAME fuzz.${short}
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   $<TARGET_FILE:${name}> -max_total_time=${GREENBODY_FUZZ_SECONDS} -seed=20261212 -timeout=10 -rss_limit_mb=2048
                   -print_final_stats=1 ${corpus} ${seeds}
           WORKING_DIRECTORY ${CMAKE_BINARY_DIR}/fuzz-artifacts)
  set_tests_properties(fuzz.${short} PROPERTIES LABELS fuzz TIMEOUT 600)
  file(MAKE_DIRECTORY ${corpus} ${CMAKE_BINARY_DIR}/fuzz-artifacts)
endfunction()

greenbody_fuzz_target(fuzz_case_file greenbody_dem)
greenbody_fuzz_target(fuzz_csv greenbody_common)
greenbody_fuzz_target(fuzz_law_file greenbody_dem)
