# C++ benchmarks (built with -DURBANFLIGHT_BUILD_BENCHMARKS=ON).
add_executable(bench_planner bench_planner.cpp)
target_link_libraries(bench_planner PRIVATE urbanflight)
target_compile_options(bench_planner PRIVATE ${URBANFLIGHT_WARNINGS})
