# A flight-software project that links an installed urbanflight.
cmake_minimum_required(VERSION 3.18)
project(cpp_consumer LANGUAGES CXX)
find_package(urbanflight 0.1 REQUIRED)
add_executable(cpp_consumer main.cpp)
target_link_libraries(cpp_consumer PRIVATE urbanflight::urbanflight)
