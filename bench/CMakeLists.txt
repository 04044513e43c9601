# Google Benchmark programs (docs/benchmarks.md; scripts/bench.sh runs them):
#   relief_bench       every stage and the whole frame per backend, the point-count and map-size
#                      sweeps, the memory-bandwidth reference and the simulator's scan rate
#   relief_bench_pcl   the PCL peer pipeline on the same scans (RELIEF_BENCH_PCL=ON, PCL found)
# The inputs come from the Embree simulator, so relief::sim is required.
option(RELIEF_BENCH_PCL "Build the PCL peer benchmark (needs libpcl-dev: scripts/setup.sh --with-pcl)" OFF)

if(NOT TARGET relief_sim)
  message(STATUS "relief: benchmarks need relief::sim (RELIEF_BUILD_SIM=ON, Embree); not building them")
  return()
endif()
find_package(benchmark REQUIRED)

add_library(relief_bench_inputs STATIC bench_inputs.cpp)
target_include_directories(relief_bench_inputs PUBLIC ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(relief_bench_inputs PUBLIC relief::relief relief::sim benchmark::benchmark OpenMP::OpenMP_CXX)
relief_warnings(relief_bench_inputs)

add_executable(relief_bench stage_bench.cpp frame_bench.cpp contention_bench.cpp bandwidth_bench.cpp sim_bench.cpp)
# The benchmarks register themselves from static initialisers; keep every object file.
target_link_libraries(relief_bench PRIVATE relief_bench_inputs benchmark::benchmark_main)
relief_warnings(relief_bench)

set(RELIEF_BENCH_SMOKE --benchmark_min_time=0.01)
if(RELIEF_BUILD_TESTS)
  # CI runs every kind of benchmark once on the smallest inputs; no timing is checked.
  add_test(NAME bench_smoke_relief
           COMMAND relief_bench ${RELIEF_BENCH_SMOKE}
                   "--benchmark_filter=/(vlp16|map:10|points:16384)/threads:1/")
  set_tests_properties(bench_smoke_relief PROPERTIES TIMEOUT 600 LABELS bench)
endif()

if(RELIEF_BENCH_PCL)
  # None of the PCL used here needs VTK, and Debian's VTK config fails in a C-less project
  # (VTK::mpi wants MPI::MPI_C): keep PCLConfig from looking for it.
  set(CMAKE_DISABLE_FIND_PACKAGE_VTK TRUE)
  find_package(PCL 1.10 QUIET COMPONENTS common filters search kdtree sample_consensus segmentation)
  if(NOT PCL_FOUND)
    message(WARNING "relief: RELIEF_BENCH_PCL=ON but PCL was not found (scripts/setup.sh --with-pcl); "
                    "not building relief_bench_pcl")
  else()
    add_executable(relief_bench_pcl pcl_peer_bench.cpp)
    target_include_directories(relief_bench_pcl SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_link_libraries(relief_bench_pcl PRIVATE relief_bench_inputs benchmark::benchmark_main ${PCL_LIBRARIES})
    relief_warnings(relief_bench_pcl)
    if(RELIEF_BUILD_TESTS)
      add_test(NAME bench_smoke_pcl
               COMMAND relief_bench_pcl ${RELIEF_BENCH_SMOKE} "--benchmark_filter=/vlp16/")
      set_tests_properties(bench_smoke_pcl PROPERTIES TIMEOUT 600 LABELS bench)
    endif()
  endif()
endif()
