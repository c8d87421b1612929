# greenbody run end to end (tests/pipeline/pipeline_cli.sh): schema errors,
# the tiny preset pipeline to its report, rerun reuse, SIGTERM/SIGKILL and
# resume, unwritable --out.
if(TARGET greenbody)
  add_test(NAME cli.pipeline COMMAND bash ${CMAKE_SOURCE_DIR}/tests/pipeline/pipeline_cli.sh $<TARGET_FILE:greenbody>
                                          ${CMAKE_BINARY_DIR}/scratch/cli_pipeline ${CMAKE_SOURCE_DIR})
  # ~1-4 min in a release build, ~8 min under ASan on a loaded 2-core machine.
  set_tests_properties(cli.pipeline PROPERTIES LABELS "cli;pipeline" TIMEOUT 1500)
endif()
