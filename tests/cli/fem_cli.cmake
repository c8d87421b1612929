# greenbody-fem on the command line (validation only: solves are tested in tests/fem).
if(TARGET greenbody-fem)
  add_test(NAME cli.fem COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/fem_cli.sh $<TARGET_FILE:greenbody-fem>
                                ${CMAKE_BINARY_DIR}/scratch/cli_fem ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.fem PROPERTIES LABELS "cli;fem" TIMEOUT 120)
endif()
