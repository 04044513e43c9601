cmake_minimum_required(VERSION 3.25)
project(relief VERSION 0.1.0 LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(RELIEF_BUILD_TESTS "Build the GoogleTest suite" ON)
option(RELIEF_BUILD_SIM "Build the Embree simulator (relief::sim)" ON)
option(RELIEF_BUILD_CLI "Build the relief command" ON)
option(RELIEF_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(RELIEF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(RELIEF_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
option(RELIEF_PYTHON "Build the Python module (pip install . turns it on; docs/python.md)" OFF)
set(RELIEF_ROS AUTO CACHE STRING "ROS 1 bags and relief_node: AUTO (when found), ON (required) or OFF (docs/ros.md)")
set_property(CACHE RELIEF_ROS PROPERTY STRINGS AUTO ON OFF)

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(OpenCL)

if(RELIEF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  add_link_options(-fsanitize=address,undefined)
endif()

# Warnings as errors on relief's own code only (not on the libraries it includes).
function(relief_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

# ---- core library: Eigen + OpenMP only -------------------------------------------------------
file(GLOB RELIEF_CORE_SOURCES CONFIGURE_DEPENDS
  src/map/*.cpp src/ground/*.cpp src/cluster/*.cpp src/geometry/*.cpp src/negative/*.cpp
  src/pipeline/*.cpp src/backend/*.cpp src/backend/cpu/*.cpp)
add_library(relief ${RELIEF_CORE_SOURCES})
add_library(relief::relief ALIAS relief)
target_include_directories(relief
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(relief PUBLIC Eigen3::Eigen PRIVATE OpenMP::OpenMP_CXX)
relief_warnings(relief)
# No fused multiply-adds: the kernels say FP_CONTRACT OFF, and the two backends must round alike
# whatever compiler or -march builds the library.
target_compile_options(relief PRIVATE -ffp-contract=off)
set_target_properties(relief PROPERTIES EXPORT_NAME relief)

# ---- OpenCL backend: kernels/*.cl embedded as strings in a generated source ----------------------
if(OpenCL_FOUND)
  file(GLOB RELIEF_KERNELS CONFIGURE_DEPENDS kernels/*.cl)
  file(GLOB RELIEF_OPENCL_SOURCES CONFIGURE_DEPENDS src/backend/opencl/*.cpp)
  set(RELIEF_KERNELS_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/relief_kernels.cpp)
  add_custom_command(OUTPUT ${RELIEF_KERNELS_CPP}
    COMMAND ${CMAKE_COMMAND} -DKERNEL_DIR=${CMAKE_CURRENT_SOURCE_DIR}/kernels -DOUT=${RELIEF_KERNELS_CPP}
            -P ${CMAKE_CURRENT_SOURCE_DIR}/src/backend/opencl/embed_kernels.cmake
    DEPENDS ${RELIEF_KERNELS} src/backend/opencl/embed_kernels.cmake
    COMMENT "Embedding kernels/*.cl" VERBATIM)
  target_sources(relief PRIVATE ${RELIEF_OPENCL_SOURCES} ${RELIEF_KERNELS_CPP})
  target_link_libraries(relief PRIVATE OpenCL::OpenCL)
  target_compile_definitions(relief PRIVATE RELIEF_HAS_OPENCL CL_TARGET_OPENCL_VERSION=120)
endif()

# ---- point-cloud and sequence files ----------------------------------------------------------
file(GLOB RELIEF_IO_SOURCES CONFIGURE_DEPENDS src/io/*.cpp)
if(RELIEF_IO_SOURCES)
  find_package(yaml-cpp REQUIRED)
  find_package(nlohmann_json 3 REQUIRED)
  add_library(relief_io ${RELIEF_IO_SOURCES})
  add_library(relief::io ALIAS relief_io)
  target_include_directories(relief_io PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
    PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(relief_io PUBLIC relief PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
  relief_warnings(relief_io)
  set_target_properties(relief_io PROPERTIES EXPORT_NAME io)
endif()

# ---- Embree simulator --------------------------------------------------------------------------
if(RELIEF_BUILD_SIM AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/sim/CMakeLists.txt)
  add_subdirectory(src/sim)
endif()

# ---- ROS 1: bags, relief_node -------------------------------------------------------------------
if(NOT RELIEF_ROS STREQUAL "OFF" AND TARGET relief_io)
  add_subdirectory(src/ros)
endif()

# ---- command line ------------------------------------------------------------------------------
if(RELIEF_BUILD_CLI AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/CMakeLists.txt)
  add_subdirectory(src/cli)
endif()

# ---- tests -------------------------------------------------------------------------------------
if(RELIEF_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(RELIEF_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(RELIEF_PYTHON)
  add_subdirectory(python)
endif()

if(RELIEF_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

# ---- install and CMake package -----------------------------------------------------------------
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmake/install.cmake)
  include(cmake/install.cmake)
endif()
