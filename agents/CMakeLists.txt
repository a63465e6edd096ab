# Pure core: standard library + Eigen only (style.md).
add_library(corral_agents_core
  src/apf.cpp
  src/contract.cpp
  src/hunter.cpp
  src/strategy.cpp)
target_include_directories(corral_agents_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(corral_agents_core PUBLIC corral_common_core corral_decision_core)
