# The in-process reference simulator (the oracle) and result writing.
add_library(corral_sim
  sim/src/sim.cpp
  sim/src/result.cpp
  sim/src/batch.cpp
  sim/src/sweep.cpp)
target_include_directories(corral_sim PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/sim/include>)
target_link_libraries(corral_sim PUBLIC corral_world_core corral_agents_core
  corral_decision_core corral_scenario nlohmann_json::nlohmann_json Threads::Threads)

# gettid and SO_SNDTIMEO answered without the kernel (cli/syscall_shim.cpp): an object
# library, so that its symbols are in every executable that links it (a static library's
# object would be left out, since nothing references it by name).
add_library(corral_syscall_shim OBJECT cli/syscall_shim.cpp)
target_link_libraries(corral_syscall_shim PUBLIC ${CMAKE_DL_LIBS} Threads::Threads)

add_executable(corral
  cli/main.cpp
  cli/cmd_sim.cpp
  cli/cmd_check.cpp
  cli/cmd_roles.cpp
  cli/cmd_launch.cpp
  cli/cmd_bench_dds.cpp
  cli/cmd_inject.cpp
  cli/cmd_sweep.cpp
  cli/batch.cpp
  cli/cmd_bench.cpp
  cli/cmd_scenario.cpp
  cli/cmd_security.cpp
  cli/dds_options.cpp)
target_link_libraries(corral PRIVATE corral_sim corral_scenario corral_syscall_shim)
target_compile_definitions(corral PRIVATE CORRAL_VERSION="${PROJECT_VERSION}"
  CORRAL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
install(TARGETS corral RUNTIME DESTINATION bin)

# The process shells (thin: DDS entities and the loop over the core calls).
add_library(corral_processes
  ${PROJECT_SOURCE_DIR}/world/process/world_process.cpp
  ${PROJECT_SOURCE_DIR}/decision/process/decision_process.cpp
  ${PROJECT_SOURCE_DIR}/agents/process/vehicle_process.cpp)
target_link_libraries(corral_processes PUBLIC corral_bus corral_sim corral_scenario)
target_link_libraries(corral PRIVATE corral_processes)

# corral sweep writes its plot script into the output folder and runs it there.
corral_embed(corral ${PROJECT_SOURCE_DIR}/tools/plot/sweep_plot.py sweep_plot_script corral::scenario)

# corral record / replay / export / plot (SQLite) and corral view (Boost.Beast).
add_subdirectory(record)
add_subdirectory(view)
