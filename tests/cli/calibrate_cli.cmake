# greenbody-calibrate on the command line.
if(TARGET greenbody-calibrate)
  add_test(NAME cli.calibrate COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/calibrate_cli.sh
                                      $<TARGET_FILE:greenbody-calibrate> $<TARGET_FILE:greenbody-dem>
                                      ${CMAKE_BINARY_DIR}/scratch/cli_calibrate ${CMAKE_SOURCE_DIR})
  set_tests_properties(cli.calibrate PROPERTIES LABELS "cli;calibrate" TIMEOUT 300)
endif()
