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
option(URBANFLIGHT_NO_EXCEPTIONS "Build the library with -fno-exceptions -fno-rtti (flight stacks; tests and bindings keep them)" OFF)

# ccache when present (a launcher given on the command line or in the environment wins).
if(URBANFLIGHT_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER AND NOT DEFINED ENV{CMAKE_CXX_COMPILER_LAUNCHER})
  find_program(URBANFLIGHT_CCACHE_PROGRAM ccache)
  if(URBANFLIGHT_CCACHE_PROGRAM)
    set(CMAKE_CXX_COMPILER_LAUNCHER "${URBANFLIGHT_CCACHE_PROGRAM}")
  endif()
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(FindEigenWithFallback)

# ---- the library -----------------------------------------------------------
file(GLOB_RECURSE URBANFLIGHT_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp")
add_library(urbanflight STATIC ${URBANFLIGHT_SOURCES})
add_library(urbanflight::urbanflight ALIAS urbanflight)
set_target_properties(urbanflight PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME urbanflight)
target_include_directories(urbanflight PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(urbanflight PUBLIC Eigen3::Eigen)
target_compile_features(urbanflight PUBLIC cxx_std_17)

set(URBANFLIGHT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
if(URBANFLIGHT_WERROR)
  list(APPEND URBANFLIGHT_WARNINGS -Werror)
endif()
target_compile_options(urbanflight PRIVATE ${URBANFLIGHT_WARNINGS})
if(URBANFLIGHT_NO_EXCEPTIONS)
  # The core's real-time and set-up paths report through Status and never throw or use RTTI
  # (docs/build.md). PUBLIC would impose the flags on consumers; they choose for themselves.
  target_compile_options(urbanflight PRIVATE -fno-exceptions -fno-rtti)
endif()

if(URBANFLIGHT_SANITIZE)
  set(URBANFLIGHT_SAN_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_compile_options(urbanflight PUBLIC ${URBANFLIGHT_SAN_FLAGS})
  target_link_options(urbanflight PUBLIC -fsanitize=address,undefined)
endif()

if(URBANFLIGHT_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "URBANFLIGHT_BUILD_FUZZERS needs clang (CXX=clang++), not ${CMAKE_CXX_COMPILER_ID}")
  endif()
  # Coverage instrumentation for the library and the harnesses; the fuzz targets
  # add -fsanitize=fuzzer (libFuzzer's main) at link time (tests/fuzz/CMakeLists.txt).
  set(URBANFLIGHT_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer -g)
  target_compile_options(urbanflight PUBLIC ${URBANFLIGHT_FUZZ_FLAGS})
  target_link_options(urbanflight PUBLIC -fsanitize=address,undefined)
endif()

# ---- install and export: find_package(urbanflight) ------------------------
install(TARGETS urbanflight EXPORT urbanflightTargets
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
  install(TARGETS _core LIBRARY DESTINATION urbanflight)
endif()

# ---- tests and benchmarks ---------------------------------------------------
if(URBANFLIGHT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests/cpp)
endif()
if(URBANFLIGHT_BUILD_TESTS OR URBANFLIGHT_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
if(URBANFLIGHT_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
