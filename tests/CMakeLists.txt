find_package(GTest REQUIRED)
include(GoogleTest)

# One test program per core library (style.md 9).
function(corral_unit_test name)
  add_executable(${name} unit/${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    CORRAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

corral_unit_test(fuzzy_test corral_decision_core)
corral_unit_test(loader_test corral_scenario)
corral_unit_test(kinematics_test corral_world_core)
corral_unit_test(apf_test corral_agents_core)
corral_unit_test(topology_test corral_world_core)
corral_unit_test(slots_test corral_decision_core)
corral_unit_test(outcome_test corral_world_core)
corral_unit_test(world_test corral_world_core)
corral_unit_test(hunter_test corral_agents_core)
