# The thin DDS layer shared by every corral process. Not a core: it is where the core
# types meet Fast DDS (translators, participant, QoS), so it links both.
add_library(corral_bus src/bus.cpp src/convert.cpp src/session.cpp src/process.cpp src/tick_filter.cpp
  src/inject.cpp src/validate.cpp src/fleet.cpp src/security.cpp src/domain_lock.cpp
  src/supervisor.cpp)
target_include_directories(corral_bus PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
target_link_libraries(corral_bus PUBLIC corral_agents_core corral_world_core corral_decision_core corral_common_core)
target_link_libraries(corral_bus PUBLIC corral_idl corral_scenario fastrtps fastcdr)
find_package(OpenSSL REQUIRED)
target_link_libraries(corral_bus PRIVATE OpenSSL::Crypto)  # the security pre-checks (security.h)
