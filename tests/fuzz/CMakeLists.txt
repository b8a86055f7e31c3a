# Fuzz harnesses (docs/fuzzing.md).
#  * Always (with the tests): each harness linked with replay_main.cpp as
#    fuzz_replay_<name>, and a ctest entry FuzzCorpus.<name> that runs the kept
#    corpus (tests/fuzz/corpus/<name>/, crash reproducers included) through it.
#  * URBANFLIGHT_BUILD_FUZZERS=ON (clang): the libFuzzer executables fuzz_<name>
#    with -fsanitize=fuzzer,address,undefined (scripts/fuzz.sh builds and runs them).
set(URBANFLIGHT_FUZZ_HARNESSES planner vehicle_allocator power)
set(URBANFLIGHT_FUZZ_CORPUS "${CMAKE_CURRENT_SOURCE_DIR}/corpus")

foreach(h IN LISTS URBANFLIGHT_FUZZ_HARNESSES)
  if(URBANFLIGHT_BUILD_TESTS)
    add_executable(fuzz_replay_${h} cpp/fuzz_${h}.cpp cpp/replay_main.cpp)
    target_link_libraries(fuzz_replay_${h} PRIVATE urbanflight)
    target_compile_options(fuzz_replay_${h} PRIVATE ${URBANFLIGHT_WARNINGS})
    add_test(NAME FuzzCorpus.${h} COMMAND fuzz_replay_${h} "${URBANFLIGHT_FUZZ_CORPUS}/${h}")
    set_tests_properties(FuzzCorpus.${h} PROPERTIES TIMEOUT 300)
  endif()
  if(URBANFLIGHT_BUILD_FUZZERS)
    add_executable(fuzz_${h} cpp/fuzz_${h}.cpp)
    target_link_libraries(fuzz_${h} PRIVATE urbanflight)
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
