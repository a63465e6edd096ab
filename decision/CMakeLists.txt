# Pure core: standard library + Eigen only (style.md).
add_library(corral_decision_core
  src/fuzzy.cpp
  src/slots.cpp
  src/decision.cpp
  src/link.cpp)
target_include_directories(corral_decision_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(corral_decision_core PUBLIC corral_common_core)
corral_embed(corral_decision_core ${CMAKE_CURRENT_SOURCE_DIR}/rules/default.rules
  default_rules_text corral::decision)

# `corral decision`: the process shell over the core (DDS: corral_bus).
add_library(corral_decision_node process/decision_node.cpp)
target_link_libraries(corral_decision_node PUBLIC corral_bus corral_decision_core)
