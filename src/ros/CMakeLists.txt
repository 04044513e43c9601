# relief_ros — ROS 1 bags in and out, and relief_node (docs/ros.md). RELIEF_ROS=AUTO builds them
# when Debian's ROS 1 packages are found (scripts/setup.sh installs them), ON requires them.
#
# The ROS packages' CMake configs (catkin's, ament's, pluginlib's) run Python scripts that import
# Debian's python3 modules (catkin_pkg, em); a python3 first on PATH (pyenv, a venv) lacks them.
# Pointing both of their interpreter variables at Debian's, in this folder only, lets them run.
if(EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3)
endif()
set(RELIEF_ROS_PACKAGES roscpp rosbag tf2 tf2_ros sensor_msgs geometry_msgs nav_msgs std_msgs
    visualization_msgs tf2_msgs)
set(RELIEF_ROS_MISSING "")
foreach(package ${RELIEF_ROS_PACKAGES})
  find_package(${package} QUIET)
  if(NOT ${package}_FOUND)
    list(APPEND RELIEF_ROS_MISSING ${package})
  endif()
endforeach()
if(RELIEF_ROS_MISSING)
  if(RELIEF_ROS STREQUAL "ON")
    message(FATAL_ERROR "RELIEF_ROS=ON but these ROS 1 packages were not found: ${RELIEF_ROS_MISSING} "
                        "(scripts/setup.sh installs them)")
  endif()
  message(STATUS "relief: ROS 1 not found (${RELIEF_ROS_MISSING}); no bag support, no relief_node")
  return()
endif()

set(RELIEF_ROS_INCLUDE_DIRS "")
set(RELIEF_ROS_LIBRARIES "")
foreach(package ${RELIEF_ROS_PACKAGES})
  list(APPEND RELIEF_ROS_INCLUDE_DIRS ${${package}_INCLUDE_DIRS})
  list(APPEND RELIEF_ROS_LIBRARIES ${${package}_LIBRARIES})
endforeach()
list(REMOVE_DUPLICATES RELIEF_ROS_INCLUDE_DIRS)

add_library(relief_ros STATIC bag.cpp messages.cpp)
target_include_directories(relief_ros PUBLIC ${PROJECT_SOURCE_DIR}/src)
# ROS's headers are not ours: system includes keep -Werror to relief's code.
target_include_directories(relief_ros SYSTEM PUBLIC ${RELIEF_ROS_INCLUDE_DIRS})
target_link_libraries(relief_ros PUBLIC relief::relief relief::io ${RELIEF_ROS_LIBRARIES})
relief_warnings(relief_ros)
# ROS 1's generated messages use std::allocator<void>::rebind, which C++20 removed; relief's
# public headers are C++17.
set_target_properties(relief_ros PROPERTIES CXX_STANDARD 17)

find_package(nlohmann_json 3 REQUIRED)
add_executable(relief_node node_main.cpp ${PROJECT_SOURCE_DIR}/src/cli/json_output.cpp)
target_link_libraries(relief_node PRIVATE relief_ros relief::io nlohmann_json::nlohmann_json)
relief_warnings(relief_node)
set_target_properties(relief_node PROPERTIES CXX_STANDARD 17)
install(TARGETS relief_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
