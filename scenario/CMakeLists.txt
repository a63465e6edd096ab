# SPDX-License-Identifier: Apache-2.0
# The scenario library: the strict YAML loader (the one place yaml-cpp is used), the
# YAML and JSON emitters and the reference page, all driven by the schema in
# corral_common_core (corral/common/scenario_schema.h).
add_library(corral_scenario
  src/loader.cpp
  src/reader.cpp
  src/census.cpp
  src/read_file.cpp
  src/text.cpp
  src/emit.cpp
  src/reference.cpp)
target_include_directories(corral_scenario PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(corral_scenario PUBLIC corral_common_core corral_decision_core
  PUBLIC nlohmann_json::nlohmann_json PRIVATE yaml-cpp)
corral_embed(corral_scenario ${PROJECT_SOURCE_DIR}/deploy/scenarios/paper-5.2.yaml
  default_scenario_text corral::scenario)
corral_embed(corral_scenario ${CMAKE_CURRENT_SOURCE_DIR}/SCENARIO.md.in
  reference_template_text corral::scenario)
