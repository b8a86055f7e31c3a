# C++ benchmarks; each prints JSON lines that benchmarks/run.py collects.
file(GLOB URBANFLIGHT_BENCH_SOURCES CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp")
foreach(src ${URBANFLIGHT_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE urbanflight)
  target_compile_options(${name} PRIVATE -O3 ${URBANFLIGHT_WARNINGS})
endforeach()
