# Fails when the given binary links a deal.II library (dem must not).
execute_process(COMMAND ldd ${BINARY} OUTPUT_VARIABLE libs RESULT_VARIABLE rc)
if(rc EQUAL 0 AND libs MATCHES "libdeal[._]II")
  message(FATAL_ERROR "${BINARY} links deal.II; dem/ must not depend on it")
endif()
