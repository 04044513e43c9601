find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
add_executable(relief_cli main.cpp json_output.cpp render.cpp commands.cpp sim_commands.cpp eval.cpp)
set_target_properties(relief_cli PROPERTIES OUTPUT_NAME relief)
target_include_directories(relief_cli PRIVATE ${PROJECT_SOURCE_DIR}/src)
# stb is a third-party header: a system include keeps -Werror to our own code.
target_include_directories(relief_cli SYSTEM PRIVATE /usr/include/stb)
target_link_libraries(relief_cli PRIVATE relief::relief relief::io relief::sim CLI11::CLI11
                      nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
relief_warnings(relief_cli)
# `detect --bag`, `simulate --bag` when ROS 1 was found (src/ros).
if(TARGET relief_ros)
  target_link_libraries(relief_cli PRIVATE relief_ros)
  target_compile_definitions(relief_cli PRIVATE RELIEF_HAS_ROS=1)
endif()
