# Benchmarks, built only with -DURBANFLIGHT_BUILD_BENCHMARKS=ON. One target per file.
add_executable(bench_power bench_power.cpp)
target_link_libraries(bench_power PRIVATE urbanflight)
target_compile_options(bench_power PRIVATE ${URBANFLIGHT_WARNINGS})
