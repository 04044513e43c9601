# relief::sim — synthetic scenes, an Embree lidar simulator and KITTI-layout sequences with ground
# truth. Kept out of the core so that a robot linking the detector links no ray tracer.
find_package(embree 3 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

file(GLOB RELIEF_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
# Writing and reading sequences goes through relief::io; without it the rest still builds.
if(NOT TARGET relief_io)
  list(REMOVE_ITEM RELIEF_SIM_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/sequence_files.cpp)
endif()

add_library(relief_sim ${RELIEF_SIM_SOURCES})
add_library(relief::sim ALIAS relief_sim)
target_include_directories(relief_sim
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(relief_sim PUBLIC relief::relief PRIVATE embree nlohmann_json::nlohmann_json OpenMP::OpenMP_CXX)
if(TARGET relief_io)
  target_link_libraries(relief_sim PUBLIC relief::io)
  target_compile_definitions(relief_sim PUBLIC RELIEF_SIM_WITH_IO=1)
else()
  target_compile_definitions(relief_sim PUBLIC RELIEF_SIM_WITH_IO=0)
endif()
relief_warnings(relief_sim)
set_target_properties(relief_sim PROPERTIES EXPORT_NAME sim)
