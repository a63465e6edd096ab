# Evaluation (docs/ARCHITECTURE.md): the referee's side of a tick, shared by the oracle
# and `corral world`: the plant and the outcome joined with the decision's output. Pure:
# standard library + Eigen, above the cores it joins.
add_library(corral_eval_core src/referee.cpp)
target_include_directories(corral_eval_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(corral_eval_core PUBLIC corral_world_core corral_decision_core corral_common_core)
