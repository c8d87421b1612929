# greenbody-dem on the command line: --help/--version/--print-defaults, the
# default cases load back, and bad input gives the documented message and exit code.
add_test(NAME cli.dem COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/dem_cli.sh $<TARGET_FILE:greenbody-dem>
                                   ${CMAKE_BINARY_DIR}/scratch/cli_dem ${CMAKE_SOURCE_DIR})
set_tests_properties(cli.dem PROPERTIES LABELS "cli;dem" TIMEOUT 120)
