# SPDX-License-Identifier: Apache-2.0
# Debug info kept apart from what is installed (run by install(CODE), cmake/package.cmake):
#   -DMODE=strip  the installed binary EXE loses its debug info and symbols and gains a
#                 .gnu_debuglink to the debug file made from SRC (the build tree's binary);
#   -DMODE=debug  that debug file, `objcopy --only-keep-debug SRC`, installed as
#                 DEBUGDIR/.build-id/XX/YYYY.debug (XX/YYYY: the binary's GNU build id),
#                 where gdb finds it (debug-file-directory /usr/lib/debug for the package).
# Both modes make the debug file the same way from the same SRC, so the CRC that the
# debuglink records is the CRC of the file that MODE=debug installs.
foreach(v MODE SRC OBJCOPY READELF)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "split-debug.cmake: ${v} is not set")
  endif()
endforeach()

function(corral_run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "split-debug.cmake: ${ARGN}: ${rc} ${err}")
  endif()
endfunction()

if(MODE STREQUAL "strip")
  if(NOT DEFINED EXE)
    message(FATAL_ERROR "split-debug.cmake: EXE is not set")
  endif()
  get_filename_component(dir "${EXE}" DIRECTORY)
  get_filename_component(name "${EXE}" NAME)
  set(tmp "${dir}/.${name}-split")
  file(REMOVE_RECURSE "${tmp}")
  file(MAKE_DIRECTORY "${tmp}")
  # The debuglink records the file's name (corral.debug) and its CRC.
  corral_run(${OBJCOPY} --only-keep-debug "${SRC}" "${tmp}/${name}.debug")
  corral_run(${OBJCOPY} --strip-all --remove-section=.comment
             "--add-gnu-debuglink=${tmp}/${name}.debug" "${EXE}")
  file(REMOVE_RECURSE "${tmp}")
elseif(MODE STREQUAL "debug")
  if(NOT DEFINED DEBUGDIR)
    message(FATAL_ERROR "split-debug.cmake: DEBUGDIR is not set")
  endif()
  execute_process(COMMAND ${READELF} -n "${SRC}" OUTPUT_VARIABLE notes RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 OR NOT notes MATCHES "Build ID: ([0-9a-f][0-9a-f])([0-9a-f]+)")
    message(FATAL_ERROR "split-debug.cmake: ${SRC} has no GNU build id (link with --build-id)")
  endif()
  set(out "${DEBUGDIR}/.build-id/${CMAKE_MATCH_1}/${CMAKE_MATCH_2}.debug")
  get_filename_component(outdir "${out}" DIRECTORY)
  file(MAKE_DIRECTORY "${outdir}")
  message(STATUS "Installing: ${out}")
  corral_run(${OBJCOPY} --only-keep-debug "${SRC}" "${out}")
  file(CHMOD "${out}" PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ)
else()
  message(FATAL_ERROR "split-debug.cmake: MODE must be strip or debug, not '${MODE}'")
endif()
