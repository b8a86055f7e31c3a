find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB URBANFLIGHT_TEST_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp")
# test_main.cpp (in the glob) is the main: FP traps on request.
list(APPEND URBANFLIGHT_TEST_SOURCES "${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter.cpp")
add_executable(urbanflight_tests ${URBANFLIGHT_TEST_SOURCES})
target_link_libraries(urbanflight_tests PRIVATE urbanflight GTest::gtest)
target_compile_options(urbanflight_tests PRIVATE ${URBANFLIGHT_WARNINGS})
if(URBANFLIGHT_EIGEN_MALLOC_GUARD)
  if(NOT URBANFLIGHT_PCH)  # else the guard is the precompiled header's first header
    target_compile_options(urbanflight_tests PRIVATE ${URBANFLIGHT_EIGEN_GUARD_FLAGS})
  endif()
  target_compile_definitions(urbanflight_tests PRIVATE URBANFLIGHT_EIGEN_MALLOC_GUARD)
endif()
if(URBANFLIGHT_PCH)
  # GoogleTest's and Eigen's headers, parsed once for the suite's units (CMakeLists.txt).
  target_precompile_headers(urbanflight_tests PRIVATE ${URBANFLIGHT_PCH_EIGEN} <gtest/gtest.h> <string>)
endif()
# Malloc-level allocation counter (alloc_counter.cpp): every malloc-family call made by
# an object of this binary, the static library included, goes through a counting wrapper.
if(CMAKE_SYSTEM_NAME STREQUAL "Linux")
  target_compile_definitions(urbanflight_tests PRIVATE URBANFLIGHT_WRAP_MALLOC)
  target_link_options(urbanflight_tests PRIVATE
    -Wl,--wrap=malloc -Wl,--wrap=calloc -Wl,--wrap=realloc -Wl,--wrap=aligned_alloc
    -Wl,--wrap=posix_memalign -Wl,--wrap=memalign)
endif()
gtest_discover_tests(urbanflight_tests DISCOVERY_TIMEOUT 60)
# Every test again with floating-point traps (test_main.cpp): invalid, divide-by-zero and
# overflow raise SIGFPE. Not in the sanitizer build (the traps find the same with either
# runtime, and that build is the slow one). Where the traps cannot be enabled (qemu-user,
# many aarch64 cores) test_main.cpp exits 77 and ctest reports the entry as skipped.
if(NOT URBANFLIGHT_SANITIZE)
  gtest_discover_tests(urbanflight_tests DISCOVERY_TIMEOUT 60 TEST_PREFIX "fptraps."
    PROPERTIES ENVIRONMENT "URBANFLIGHT_FP_TRAPS=1" SKIP_RETURN_CODE 77)
endif()

# Install the library into a scratch prefix, then configure, build and run
# examples/cpp_consumer against it with find_package(urbanflight).
if(NOT URBANFLIGHT_SANITIZE)
  add_test(NAME InstallAndConsume
    COMMAND ${CMAKE_COMMAND}
      -DBUILD_DIR=${CMAKE_BINARY_DIR}
      -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
      -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer_check
      -DGENERATOR=${CMAKE_GENERATOR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/install_and_consume.cmake)
  set_tests_properties(InstallAndConsume PROPERTIES TIMEOUT 600)
endif()

# URBANFLIGHT_NO_EXCEPTIONS: a consumer compiled with -fno-exceptions -fno-rtti, as embedded
# flight stacks build, includes every public header and plans and simulates with the library
# (itself built that way; scripts/cross.sh).
if(URBANFLIGHT_NO_EXCEPTIONS)
  add_executable(urbanflight_noexcept_consumer no_exceptions_consumer.cpp)
  target_link_libraries(urbanflight_noexcept_consumer PRIVATE urbanflight)
  target_compile_options(urbanflight_noexcept_consumer PRIVATE ${URBANFLIGHT_WARNINGS} -fno-exceptions -fno-rtti)
  add_test(NAME NoExceptionsConsumer COMMAND urbanflight_noexcept_consumer)
endif()
