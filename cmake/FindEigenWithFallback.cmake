# Eigen 3.4: a system Eigen (Debian's libeigen3-dev) first; otherwise the PyPI wheel
# cmeel-eigen, whose headers and Eigen3Config.cmake live in <site-packages>/cmeel.prefix.
#
# `pip install .` and wheels built from the sdist always have cmeel-eigen: it is in
# pyproject.toml's build-system.requires, so it is installed into pip's isolated build
# environment. That environment is not a venv: pip puts it on the interpreter's sys.path
# (PYTHONPATH), so the prefix is looked up through the build's own Python (Python_EXECUTABLE,
# which scikit-build-core passes) rather than guessed from sysconfig. A plain CMake build finds a
# cmeel-eigen installed into whichever python3 is on PATH the same way.
#
# -DURBANFLIGHT_EIGEN_SYSTEM=OFF skips the system search, so that the fallback is exercised on a
# machine that has the Debian package (scripts/install_check.sh).
option(URBANFLIGHT_EIGEN_SYSTEM "Look for a system Eigen before the cmeel-eigen wheel" ON)

if(URBANFLIGHT_EIGEN_SYSTEM)
  find_package(Eigen3 3.4 QUIET NO_MODULE)
endif()
if(NOT Eigen3_FOUND)
  if(NOT Python_EXECUTABLE)
    find_package(Python 3 QUIET COMPONENTS Interpreter)
  endif()
  set(_uf_cmeel_prefixes "")
  if(Python_EXECUTABLE)
    execute_process(COMMAND "${Python_EXECUTABLE}" -c
      "import os, sys; print(';'.join(os.path.join(p, 'cmeel.prefix') for p in sys.path if p and os.path.isdir(os.path.join(p, 'cmeel.prefix'))))"
      OUTPUT_VARIABLE _uf_cmeel_prefixes OUTPUT_STRIP_TRAILING_WHITESPACE
      RESULT_VARIABLE _uf_cmeel_rc ERROR_QUIET)
    if(NOT _uf_cmeel_rc EQUAL 0)
      set(_uf_cmeel_prefixes "")
    endif()
  endif()
  if(_uf_cmeel_prefixes)
    find_package(Eigen3 3.4 QUIET NO_MODULE PATHS ${_uf_cmeel_prefixes} NO_DEFAULT_PATH)
  endif()
  if(NOT Eigen3_FOUND)
    if(URBANFLIGHT_EIGEN_SYSTEM)
      set(_uf_where "no system Eigen3Config.cmake (Debian: apt-get install libeigen3-dev) and ")
    else()
      set(_uf_where "URBANFLIGHT_EIGEN_SYSTEM=OFF skipped the system Eigen, and ")
    endif()
    message(FATAL_ERROR "urbanflight needs Eigen 3.4: ${_uf_where}no cmeel-eigen wheel on the "
      "sys.path of ${Python_EXECUTABLE} (searched: '${_uf_cmeel_prefixes}'). `pip install .` installs "
      "cmeel-eigen itself (pyproject.toml build-system.requires); for a plain CMake build run "
      "`python3 -m pip install cmeel-eigen` or pass -DEigen3_DIR=<dir with Eigen3Config.cmake>.")
  endif()
endif()
message(STATUS "urbanflight: Eigen ${Eigen3_VERSION} from ${Eigen3_DIR}")
