# Pure core: standard library + Eigen only (style.md).
add_library(corral_world_core
  src/kinematics.cpp
  src/world.cpp
  src/target.cpp
  src/outcome.cpp
  src/trajectory.cpp
  src/events.cpp)
target_include_directories(corral_world_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(corral_world_core PUBLIC corral_common_core corral_agents_core)
