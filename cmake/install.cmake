# SPDX-License-Identifier: Apache-2.0
# The installed binary stripped, its debug info kept apart (cmake/split-debug.cmake), in two
# install components:
#   corral  bin/corral without debug info or symbols, with a .gnu_debuglink;
#   dbgsym  lib/debug/.build-id/XX/YYYY.debug, its debug info (gdb finds it by build id).
# `cmake --install build --prefix P` installs both. Included after add_subdirectory(tools),
# so that bin/corral is installed before it is stripped (policy CMP0082: install rules run
# in the order of the calls).
include(GNUInstallDirs)
find_program(CORRAL_OBJCOPY NAMES objcopy ${CMAKE_OBJCOPY} REQUIRED)
find_program(CORRAL_READELF NAMES readelf ${CMAKE_READELF} REQUIRED)

set(corral_split "${PROJECT_SOURCE_DIR}/cmake/split-debug.cmake")
install(CODE "execute_process(COMMAND \"${CMAKE_COMMAND}\" -DMODE=strip
  \"-DSRC=$<TARGET_FILE:corral>\" \"-DOBJCOPY=${CORRAL_OBJCOPY}\" \"-DREADELF=${CORRAL_READELF}\"
  \"-DEXE=\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_BINDIR}/corral\"
  -P \"${corral_split}\" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR \"stripping the installed corral failed\")
endif()" COMPONENT corral)
install(CODE "execute_process(COMMAND \"${CMAKE_COMMAND}\" -DMODE=debug
  \"-DSRC=$<TARGET_FILE:corral>\" \"-DOBJCOPY=${CORRAL_OBJCOPY}\" \"-DREADELF=${CORRAL_READELF}\"
  \"-DDEBUGDIR=\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/debug\"
  -P \"${corral_split}\" RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR \"installing corral's debug info failed\")
endif()" COMPONENT dbgsym)

