# greenbody-dem compact / crush on the command line: every bundled example
# case loads (--dry-run), a tiny compaction + crush runs end to end, resume and
# bad input give the documented exit codes.
add_test(NAME cli.dem_examples COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/dem_examples.sh $<TARGET_FILE:greenbody-dem>
                                            ${CMAKE_BINARY_DIR}/scratch/cli_dem_examples ${CMAKE_SOURCE_DIR})
set_tests_properties(cli.dem_examples PROPERTIES LABELS "cli;dem" TIMEOUT 300)
