# The strict YAML loader: the one place yaml-cpp is used.
add_library(corral_scenario
  scenario/src/loader.cpp
  scenario/src/emit.cpp)
target_include_directories(corral_scenario PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/scenario/include>)
target_link_libraries(corral_scenario PUBLIC corral_common_core corral_decision_core
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json)
corral_embed(corral_scenario ${PROJECT_SOURCE_DIR}/deploy/scenarios/paper-5.2.yaml
  default_scenario_text corral::scenario)

# The in-process reference simulator (the oracle) and result writing.
add_library(corral_sim
  sim/src/sim.cpp
  sim/src/result.cpp
  sim/src/batch.cpp)
target_include_directories(corral_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sim/include>)
target_link_libraries(corral_sim PUBLIC corral_world_core corral_agents_core
  corral_decision_core corral_scenario nlohmann_json::nlohmann_json Threads::Threads)

add_executable(corral
  cli/main.cpp
  cli/cmd_sim.cpp
  cli/cmd_check.cpp)
target_link_libraries(corral PRIVATE corral_sim corral_scenario)
target_compile_definitions(corral PRIVATE CORRAL_VERSION="${PROJECT_VERSION}")
install(TARGETS corral RUNTIME DESTINATION bin)
