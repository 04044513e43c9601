# An outside project that uses an installed relief through its CMake package.
cmake_minimum_required(VERSION 3.25)
project(relief_consumer LANGUAGES CXX)
find_package(relief CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE relief::relief)
