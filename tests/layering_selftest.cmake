# SPDX-License-Identifier: Apache-2.0
# Configures corral with CORRAL_LAYERING_SELFTEST=ON (a core linked against another core
# above it and against Fast DDS) and expects the configure step to fail with the layering
# message; then configures without it and expects success (the check does not always fail).
file(REMOVE_RECURSE ${BIN})
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC} -B ${BIN}/bad -DCORRAL_LAYERING_SELFTEST=ON
                -DBUILD_TESTING=OFF RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(rc EQUAL 0)
  message(FATAL_ERROR "a bad link configured without error:\n${out}\n${err}")
endif()
if(NOT err MATCHES "corral layering: corral_world_core links corral_agents_core")
  message(FATAL_ERROR "the configure failed, but not on the layering check:\n${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${SRC} -B ${BIN}/good -DBUILD_TESTING=OFF
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the layering check fails the shipped build:\n${err}")
endif()
file(REMOVE_RECURSE ${BIN})
message(STATUS "layering check: the bad link fails, the shipped links pass")
