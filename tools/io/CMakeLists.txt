# SPDX-License-Identifier: Apache-2.0
# Output files written through a temporary name and renamed when complete (issue 25): the
# one writer of every output (result.json, run.json, trajectory.csv, exports, markers).
add_library(corral_io src/atomic_file.cpp)
target_include_directories(corral_io PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
