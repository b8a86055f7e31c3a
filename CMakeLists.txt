cmake_minimum_required(VERSION 3.18)
project(urbanflight VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(URBANFLIGHT_BUILD_TESTS "Build the GoogleTest units (ctest)" ON)
option(URBANFLIGHT_BUILD_PYTHON "Build the pybind11 extension urbanflight._core" OFF)
option(URBANFLIGHT_BUILD_BENCHMARKS "Build the C++ benchmarks" OFF)
option(URBANFLIGHT_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(URBANFLIGHT_WERROR "Treat warnings as errors" OFF)
option(URBANFLIGHT_BUILD_FUZZERS "Build the libFuzzer harnesses (clang; docs/fuzzing.md)" OFF)
option(URBANFLIGHT_CCACHE "Compile through ccache when it is installed" ON)
option(URBANFLIGHT_PYTHON_LTO "Link-time optimisation of the Python extension (pybind11's default; slow link)" OFF)
option(URBANFLIGHT_PCH "Precompiled headers: Eigen (library, tests), GoogleTest, pybind11 (extension)" ON)
option(URBANFLIGHT_NO_EXCEPTIONS "Build the library with -fno-exceptions -fno-rtti (flight stacks; tests and bindings keep them)" OFF)

# ccache when present (a launcher given on the command line or in the environment wins).
if(URBANFLIGHT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER AND NOT DEFINED ENV{CMAKE_CXX_COMPILER_LAUNCHER})
  find_program(URBANFLIGHT_CCACHE_PROGRAM ccache)
  if(URBANFLIGHT_CCACHE_PROGRAM)
    # Through cmake/ccache_launcher.sh.in: the base directory is the deepest folder that holds
    # both the source and the build folder (none when that is /).
    set(URBANFLIGHT_CCACHE_BASEDIR "${CMAKE_SOURCE_DIR}")
    while(NOT URBANFLIGHT_CCACHE_BASEDIR STREQUAL "/")
      string(FIND "${CMAKE_BINARY_DIR}/" "${URBANFLIGHT_CCACHE_BASEDIR}/" at)
      if(at EQUAL 0)
        break()
      endif()
      get_filename_component(URBANFLIGHT_CCACHE_BASEDIR "${URBANFLIGHT_CCACHE_BASEDIR}" DIRECTORY)
    endwhile()
    if(URBANFLIGHT_CCACHE_BASEDIR STREQUAL "/")
      set(URBANFLIGHT_CCACHE_BASEDIR "")
    endif()
    set(URBANFLIGHT_CCACHE_SLOPPINESS "")
    if(URBANFLIGHT_PCH)
      set(URBANFLIGHT_CCACHE_SLOPPINESS "pch_defines,time_macros")
    endif()
    configure_file(cmake/ccache_launcher.sh.in "${CMAKE_BINARY_DIR}/ccache_launcher.sh" @ONLY)
    set(CMAKE_CXX_COMPILER_LAUNCHER /bin/sh "${CMAKE_BINARY_DIR}/ccache_launcher.sh")
  endif()
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FindEigenWithFallback)

# ---- the library: one target per concern ------------------------------------
# Each concern (include/urbanflight/<c>/ + src/<c>/) is its own static library that links
# only the concerns it may depend on (docs/build.md, "Layering"). Its headers reach the
# compiler through a per-concern include root in the build tree, so a source that includes a
# header of a concern it does not link fails to compile: the dependency direction is enforced
# by the build, not by review (tests/layering checks it with a deliberate back-edge).
# urbanflight::urbanflight stays the umbrella target for consumers.
set(URBANFLIGHT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(URBANFLIGHT_WERROR)
  list(APPEND URBANFLIGHT_WARNINGS -Werror)
endif()

# Eigen's heap guard for the real-time allocation tests (tests/cpp/eigen_malloc_guard.hpp):
# the library and the tests are compiled with EIGEN_RUNTIME_NO_MALLOC and an eigen_assert
# that counts forbidden allocations. On by default in a test build (not with benchmarks,
# whose timings would include the checks); the Python module is built without tests.
include(CMakeDependentOption)
cmake_dependent_option(URBANFLIGHT_EIGEN_MALLOC_GUARD "Compile with Eigen's runtime heap guard (tests)" ON
  "URBANFLIGHT_BUILD_TESTS;NOT URBANFLIGHT_BUILD_BENCHMARKS" OFF)
if(URBANFLIGHT_EIGEN_MALLOC_GUARD)
  set(URBANFLIGHT_EIGEN_GUARD_FLAGS -include "${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/eigen_malloc_guard.hpp")
endif()
# Precompiled headers (URBANFLIGHT_PCH, docs/build.md "Build time"): only third-party and
# standard headers, never urbanflight's own (the layering below stays the compiler's to enforce).
# A precompiled header must be the first thing a unit sees, so with them the heap guard is the
# first header of each one instead of an -include of its own.
set(URBANFLIGHT_PCH_EIGEN <Eigen/Core> <Eigen/Geometry> <algorithm> <array> <cmath> <cstdint> <limits> <vector>)
if(URBANFLIGHT_EIGEN_MALLOC_GUARD)
  list(PREPEND URBANFLIGHT_PCH_EIGEN "${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/eigen_malloc_guard.hpp")
endif()
if(URBANFLIGHT_SANITIZE)
  set(URBANFLIGHT_SAN_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
endif()
if(URBANFLIGHT_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "URBANFLIGHT_BUILD_FUZZERS needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Coverage instrumentation for the library and the harnesses; the fuzz targets
  # add -fsanitize=fuzzer (libFuzzer's main) at link time (tests/fuzz/CMakeLists.txt).
  set(URBANFLIGHT_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer -g)
endif()

# The concerns in dependency order, each with the concerns it may use (directly; the rest
# comes transitively). This table is the layering: change it only with docs/build.md.
set(URBANFLIGHT_CONCERNS core vehicle environment wind dynamics power planning estimation control
    allocation sim)
set(URBANFLIGHT_DEPS_core "")
set(URBANFLIGHT_DEPS_vehicle core)
set(URBANFLIGHT_DEPS_environment core)
set(URBANFLIGHT_DEPS_wind core environment)
set(URBANFLIGHT_DEPS_dynamics core vehicle wind)
set(URBANFLIGHT_DEPS_power core vehicle)
set(URBANFLIGHT_DEPS_planning core vehicle)
set(URBANFLIGHT_DEPS_estimation core vehicle)
set(URBANFLIGHT_DEPS_control core vehicle)
set(URBANFLIGHT_DEPS_allocation core vehicle)
set(URBANFLIGHT_DEPS_sim core vehicle environment wind dynamics planning estimation control allocation)

set(URBANFLIGHT_LAYERED_INCLUDE "${CMAKE_CURRENT_BINARY_DIR}/layered_include")
# Flags every concern library is compiled with (the probes of tests/cmake reuse them).
function(urbanflight_concern_flags target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  target_compile_options(${target} PRIVATE ${URBANFLIGHT_WARNINGS})
  if(URBANFLIGHT_NO_EXCEPTIONS)
    # The core's real-time and set-up paths report through Status and never throw or use RTTI
    # (docs/build.md). PUBLIC would impose the flags on consumers; they choose for themselves.
    target_compile_options(${target} PRIVATE -fno-exceptions -fno-rtti)
  endif()
  if(URBANFLIGHT_EIGEN_MALLOC_GUARD)
    if(NOT URBANFLIGHT_PCH)  # else the guard is the precompiled header's first header
      target_compile_options(${target} PRIVATE ${URBANFLIGHT_EIGEN_GUARD_FLAGS})
    endif()
    target_compile_definitions(${target} PRIVATE URBANFLIGHT_EIGEN_MALLOC_GUARD)
  endif()
  if(URBANFLIGHT_PCH)
    # Every concern target has these same flags, so all share one precompiled Eigen header.
    if(target STREQUAL "urbanflight_pch")
      target_precompile_headers(${target} PRIVATE ${URBANFLIGHT_PCH_EIGEN})
    else()
      target_precompile_headers(${target} REUSE_FROM urbanflight_pch)
    endif()
  endif()
  if(URBANFLIGHT_SANITIZE)
    target_compile_options(${target} PUBLIC ${URBANFLIGHT_SAN_FLAGS})
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
  if(URBANFLIGHT_BUILD_FUZZERS)
    target_compile_options(${target} PUBLIC ${URBANFLIGHT_FUZZ_FLAGS})
    target_link_options(${target} PUBLIC -fsanitize=address,undefined)
  endif()
endfunction()

if(URBANFLIGHT_PCH)
  # Builds the concern targets' shared precompiled header (an object library linked nowhere).
  set(pch_src "${CMAKE_CURRENT_BINARY_DIR}/urbanflight_pch.cpp")
  if(NOT EXISTS "${pch_src}")
    file(WRITE "${pch_src}" "// The unit that builds the library's precompiled header (CMakeLists.txt).\n")
  endif()
  add_library(urbanflight_pch OBJECT "${pch_src}")
  set_target_properties(urbanflight_pch PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(urbanflight_pch PRIVATE Eigen3::Eigen)
  urbanflight_concern_flags(urbanflight_pch)
endif()

set(URBANFLIGHT_CONCERN_TARGETS "")
foreach(c IN LISTS URBANFLIGHT_CONCERNS)
  # include/urbanflight/<c> seen as <root_c>/urbanflight/<c>: only this concern's headers.
  set(root "${URBANFLIGHT_LAYERED_INCLUDE}/${c}")
  file(MAKE_DIRECTORY "${root}/urbanflight")
  if(NOT EXISTS "${root}/urbanflight/${c}")
    file(CREATE_LINK "${CMAKE_CURRENT_SOURCE_DIR}/include/urbanflight/${c}" "${root}/urbanflight/${c}" SYMBOLIC)
  endif()
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/${c}/*.cpp")
  add_library(urbanflight_${c} STATIC ${srcs})
  add_library(urbanflight::${c} ALIAS urbanflight_${c})
  set_target_properties(urbanflight_${c} PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME ${c})
  target_include_directories(urbanflight_${c} PUBLIC
    $<BUILD_INTERFACE:${root}>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(urbanflight_${c} PUBLIC Eigen3::Eigen)
  foreach(d IN LISTS URBANFLIGHT_DEPS_${c})
    target_link_libraries(urbanflight_${c} PUBLIC urbanflight_${d})
  endforeach()
  urbanflight_concern_flags(urbanflight_${c})
  list(APPEND URBANFLIGHT_CONCERN_TARGETS urbanflight_${c})
endforeach()

add_library(urbanflight INTERFACE)
add_library(urbanflight::urbanflight ALIAS urbanflight)
set_target_properties(urbanflight PROPERTIES EXPORT_NAME urbanflight)
target_link_libraries(urbanflight INTERFACE ${URBANFLIGHT_CONCERN_TARGETS})

# ---- install and export: find_package(urbanflight) ------------------------
install(TARGETS urbanflight ${URBANFLIGHT_CONCERN_TARGETS} EXPORT urbanflightTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(DIRECTORY include/urbanflight DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT urbanflightTargets NAMESPACE urbanflight::
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/urbanflight)
configure_package_config_file(cmake/urbanflightConfig.cmake.in
  "${CMAKE_CURRENT_BINARY_DIR}/urbanflightConfig.cmake"
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/urbanflight)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/urbanflightConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/urbanflightConfig.cmake"
  "${CMAKE_CURRENT_BINARY_DIR}/urbanflightConfigVersion.cmake"
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/urbanflight)

# ---- Python extension (scikit-build-core sets URBANFLIGHT_BUILD_PYTHON) -----
if(URBANFLIGHT_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.12 CONFIG REQUIRED)
  file(GLOB URBANFLIGHT_BINDINGS CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp")
  # pybind11_add_module adds -flto by default unless CMAKE_INTERPROCEDURAL_OPTIMIZATION is defined.
  # The extension is glue around the static library (built without LTO, so no cross-library
  # inlining is lost) and its LTO link was the longest step of every rebuild, cached units or not
  # (docs/build.md, "Build time").
  set(CMAKE_INTERPROCEDURAL_OPTIMIZATION ${URBANFLIGHT_PYTHON_LTO})
  pybind11_add_module(_core MODULE ${URBANFLIGHT_BINDINGS})
  unset(CMAKE_INTERPROCEDURAL_OPTIMIZATION)
  target_link_libraries(_core PRIVATE urbanflight)
  target_compile_options(_core PRIVATE -Wall -Wextra)
  if(URBANFLIGHT_PCH)
    # pybind11's headers are a third of each binding unit's compile time.
    target_precompile_headers(_core PRIVATE <pybind11/pybind11.h> <pybind11/eigen.h> <pybind11/numpy.h>
      <pybind11/stl.h> <Eigen/Core> <Eigen/Geometry> <memory> <string> <vector>)
  endif()
  install(TARGETS _core LIBRARY DESTINATION urbanflight)
endif()

# ---- tests and benchmarks ---------------------------------------------------
if(URBANFLIGHT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
  add_subdirectory(tests/layering)
endif()
if(URBANFLIGHT_BUILD_TESTS OR URBANFLIGHT_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(URBANFLIGHT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
