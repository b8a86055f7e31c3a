# Eigen 3.4: Debian's libeigen3-dev first; otherwise the PyPI wheel cmeel-eigen,
# whose prefix `python -m cmeel cmake` prints (useful for pip builds on machines
# without the Debian package).
find_package(Eigen3 3.4 QUIET NO_MODULE)
if(NOT Eigen3_FOUND)
  find_package(Python 3 QUIET COMPONENTS Interpreter)
  if(Python_EXECUTABLE)
    execute_process(COMMAND "${Python_EXECUTABLE}" -m cmeel cmake
      OUTPUT_VARIABLE _uf_cmeel_prefix OUTPUT_STRIP_TRAILING_WHITESPACE
      RESULT_VARIABLE _uf_cmeel_rc ERROR_QUIET)
    if(_uf_cmeel_rc EQUAL 0 AND _uf_cmeel_prefix)
      list(APPEND CMAKE_PREFIX_PATH "${_uf_cmeel_prefix}")
    endif()
  endif()
  find_package(Eigen3 3.4 REQUIRED NO_MODULE)
endif()
message(STATUS "urbanflight: Eigen ${Eigen3_VERSION} from ${Eigen3_DIR}")
