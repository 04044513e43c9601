# relief's Python module, built by `pip install .` (pyproject.toml: scikit-build-core sets
# RELIEF_PYTHON and finds nanobind in pip's build environment). docs/python.md says why nanobind.
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(nanobind CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
if(NOT TARGET relief_io OR NOT TARGET relief_sim)
  message(FATAL_ERROR "RELIEF_PYTHON needs relief::io and relief::sim (yaml-cpp, nlohmann-json, Embree 3)")
endif()

# NB_STATIC: nanobind's runtime goes into the module, so the wheel needs nothing of nanobind's.
# The JSON of `relief detect` (to_dict) is the CLI's own writer, compiled in here too.
nanobind_add_module(_relief NB_STATIC relief_module.cpp ${PROJECT_SOURCE_DIR}/src/cli/json_output.cpp)
target_include_directories(_relief PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(_relief PRIVATE relief::relief relief::io relief::sim nlohmann_json::nlohmann_json)
install(TARGETS _relief LIBRARY DESTINATION relief COMPONENT python)
