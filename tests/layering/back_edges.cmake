# Builds each back-edge probe (target=header, comma-separated in PROBES) and requires the
# compile to fail on that header being unreachable, i.e. the include root of the concern does
# not expose it (tests/layering/CMakeLists.txt).
string(REPLACE "," ";" probes "${PROBES}")
foreach(p IN LISTS probes)
  string(REPLACE "=" ";" kv "${p}")
  list(GET kv 0 target)
  list(GET kv 1 header)
  execute_process(COMMAND ${CMAKE_COMMAND} --build "${BUILD_DIR}" --target ${target}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(rc EQUAL 0)
    message(FATAL_ERROR "back-edge not refused: ${target} compiled although it includes ${header}")
  endif()
  string(FIND "${out}${err}" "${header}: No such file" at)
  if(at EQUAL -1)
    message(FATAL_ERROR "${target} failed, but not on the unreachable ${header}:\n${out}${err}")
  endif()
  message(STATUS "refused as it should: ${target} (${header})")
endforeach()
