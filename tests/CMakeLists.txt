find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per area; each tests/<area>/*.cpp set becomes relief_test_<area>.
function(relief_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR})
  relief_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES ENVIRONMENT "RELIEF_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

file(GLOB CORE_TESTS CONFIGURE_DEPENDS core/*.cpp)
relief_add_test(relief_test_core SOURCES ${CORE_TESTS} LIBS relief::relief OpenMP::OpenMP_CXX)

file(GLOB IO_TESTS CONFIGURE_DEPENDS io/*.cpp)
if(IO_TESTS AND TARGET relief_io)
  relief_add_test(relief_test_io SOURCES ${IO_TESTS} LIBS relief::io)
endif()

file(GLOB SIM_TESTS CONFIGURE_DEPENDS sim/*.cpp)
if(SIM_TESTS AND TARGET relief_sim)
  relief_add_test(relief_test_sim SOURCES ${SIM_TESTS} LIBS relief::sim)
endif()

file(GLOB SCENE_TESTS CONFIGURE_DEPENDS scenes/*.cpp)
if(SCENE_TESTS AND TARGET relief_sim)
  relief_add_test(relief_test_scenes SOURCES ${SCENE_TESTS} ${PROJECT_SOURCE_DIR}/src/cli/eval.cpp
                  LIBS relief::sim relief::relief)
endif()

file(GLOB RELIABILITY_TESTS CONFIGURE_DEPENDS reliability/*.cpp)
if(RELIABILITY_TESTS AND TARGET relief_sim)
  relief_add_test(relief_test_reliability SOURCES ${RELIABILITY_TESTS} LIBS relief::relief relief::sim OpenMP::OpenMP_CXX)
endif()

file(GLOB OPENCL_TESTS CONFIGURE_DEPENDS opencl/*.cpp)
if(OPENCL_TESTS AND OpenCL_FOUND)
  set(OPENCL_TEST_LIBS relief::relief OpenCL::OpenCL OpenMP::OpenMP_CXX)
  if(TARGET relief_sim)
    list(APPEND OPENCL_TEST_LIBS relief::sim)
  endif()
  relief_add_test(relief_test_opencl SOURCES ${OPENCL_TESTS} LIBS ${OPENCL_TEST_LIBS})
  target_compile_definitions(relief_test_opencl PRIVATE CL_TARGET_OPENCL_VERSION=120
                             RELIEF_TEST_WITH_SIM=$<BOOL:$<TARGET_EXISTS:relief_sim>>)
endif()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cli/CMakeLists.txt)
  add_subdirectory(cli)
endif()

# The installed CMake package works for an outside project.
add_test(NAME package_consumer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/package/check_package.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})

# ROS 1 bags (src/ros): built with relief_ros. C++17, as ROS 1's generated messages need.
file(GLOB ROS_TESTS CONFIGURE_DEPENDS ros/*_test.cpp)
if(ROS_TESTS AND TARGET relief_ros AND TARGET relief_sim)
  relief_add_test(relief_test_ros SOURCES ${ROS_TESTS} LIBS relief_ros relief::sim)
  set_target_properties(relief_test_ros PROPERTIES CXX_STANDARD 17)
endif()
if(TARGET relief_node AND TARGET relief_sim)
  find_package(nlohmann_json 3 REQUIRED)
  add_executable(relief_node_check ros/node_check.cpp)
  target_link_libraries(relief_node_check PRIVATE relief_ros relief::sim nlohmann_json::nlohmann_json GTest::gtest)
  target_include_directories(relief_node_check PRIVATE ${PROJECT_SOURCE_DIR}/src)
  set_target_properties(relief_node_check PROPERTIES CXX_STANDARD 17)
  relief_warnings(relief_node_check)
  add_test(NAME ros_node COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/node_test.sh $<TARGET_FILE:relief_node>
                                 $<TARGET_FILE:relief_node_check>)
  set_tests_properties(ros_node PROPERTIES TIMEOUT 300)
endif()
if(TARGET relief_ros AND TARGET relief_cli)
  add_test(NAME ros_bag_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros/bag_cli_test.sh $<TARGET_FILE:relief_cli>)
  set_tests_properties(ros_bag_cli PROPERTIES TIMEOUT 300)
endif()
