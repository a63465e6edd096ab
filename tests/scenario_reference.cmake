# SPDX-License-Identifier: Apache-2.0
# docs/SCENARIO.md must be exactly what `corral scenario keys --markdown` prints (the key
# tables come from the schema the loader reads; the prose from scenario/SCENARIO.md.in).
# Run as: cmake -DCORRAL=bin -DDOC=docs/SCENARIO.md -DOUT=generated.md -P scenario_reference.cmake
execute_process(COMMAND ${CORRAL} scenario keys --markdown OUTPUT_FILE ${OUT} RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "corral scenario keys --markdown exited ${rc}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUT} ${DOC} RESULT_VARIABLE differ)
if(NOT differ EQUAL 0)
  message(FATAL_ERROR "${DOC} is not the generated reference (${OUT}); regenerate it:\n"
                      "  corral scenario keys --markdown > docs/SCENARIO.md")
endif()
