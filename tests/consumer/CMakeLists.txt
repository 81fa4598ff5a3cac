# A downstream project that uses the *installed* qdgrasp package, as a robotics codebase would.
cmake_minimum_required(VERSION 3.25)
project(qdgrasp_consumer LANGUAGES CXX)

find_package(qdgrasp 0.1 REQUIRED)

add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE qdgrasp::qdgrasp)
