# libFuzzer targets for the relief::io parsers (clang only). Not part of the default build; the
# top-level CMakeLists.txt enables them with
#
#   option(RELIEF_FUZZ "Build the libFuzzer targets in tests/fuzz (clang only)" OFF)
#   if(RELIEF_FUZZ)
#     add_subdirectory(tests/fuzz)
#   endif()
#
# Build and run (each target also takes -max_total_time=60, -jobs=N, ...):
#   CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DRELIEF_FUZZ=ON -DRELIEF_BUILD_SIM=OFF
#   cmake --build build-fuzz --target relief_fuzz
#   build-fuzz/tests/fuzz/fuzz_pcd -dict=tests/fuzz/pcd.dict /tmp/pcd_corpus tests/fuzz/corpus/pcd
# ctest runs every target once over its seed corpus (tests named fuzz_<name>_corpus).
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(WARNING "RELIEF_FUZZ needs clang (libFuzzer); tests/fuzz is skipped with ${CMAKE_CXX_COMPILER_ID}")
  return()
endif()

set(RELIEF_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/../..)
set(RELIEF_FUZZ_SANITIZERS -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer -g)

# The parsers are compiled again with coverage instrumentation (fuzzer-no-link), which the
# ordinary relief_io library lacks; without it libFuzzer would mutate blindly.
find_package(yaml-cpp REQUIRED)
file(GLOB RELIEF_FUZZ_IO_SOURCES CONFIGURE_DEPENDS ${RELIEF_ROOT}/src/io/*.cpp)
add_library(relief_io_fuzz STATIC ${RELIEF_FUZZ_IO_SOURCES})
target_include_directories(relief_io_fuzz PUBLIC ${RELIEF_ROOT}/include PRIVATE ${RELIEF_ROOT}/src)
target_compile_options(relief_io_fuzz PRIVATE -fsanitize=fuzzer-no-link ${RELIEF_FUZZ_SANITIZERS}
                       -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(relief_io_fuzz PUBLIC relief PRIVATE yaml-cpp)
target_compile_features(relief_io_fuzz PUBLIC cxx_std_20)

# `relief render` and the detect JSON writer (src/cli), compiled here with the same
# instrumentation; the CLI program itself is not needed.
find_package(nlohmann_json 3 REQUIRED)
add_library(relief_cli_fuzz STATIC ${RELIEF_ROOT}/src/cli/render.cpp ${RELIEF_ROOT}/src/cli/json_output.cpp)
target_include_directories(relief_cli_fuzz PUBLIC ${RELIEF_ROOT}/src)
target_include_directories(relief_cli_fuzz SYSTEM PRIVATE /usr/include/stb)
target_compile_options(relief_cli_fuzz PRIVATE -fsanitize=fuzzer-no-link ${RELIEF_FUZZ_SANITIZERS}
                       -Wall -Wextra -Wpedantic -Werror)
target_link_libraries(relief_cli_fuzz PUBLIC relief_io_fuzz nlohmann_json::nlohmann_json)

add_custom_target(relief_fuzz)
foreach(name pcd ply kitti poses config render json point_cloud2)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${RELIEF_FUZZ_SANITIZERS}
                         -Wall -Wextra -Wpedantic -Werror)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${RELIEF_FUZZ_SANITIZERS})
  target_link_libraries(fuzz_${name} PRIVATE relief_io_fuzz)
  if(name STREQUAL "render" OR name STREQUAL "json")
    target_link_libraries(fuzz_${name} PRIVATE relief_cli_fuzz)
  endif()
  add_dependencies(relief_fuzz fuzz_${name})
  # Replays the seed corpus once (regressions found by fuzzing live there too).
  add_test(NAME fuzz_${name}_corpus
           COMMAND fuzz_${name} -runs=0 ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
endforeach()
