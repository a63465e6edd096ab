# SPDX-License-Identifier: Apache-2.0
# corral's libFuzzer targets (docs/FAULTS.md): a separate build with clang, ASan and
# UBSan, never the main gcc build. The suite configures and builds it (test fuzz_build)
# and runs each target for a bounded time on a seed corpus; a longer run is
#   cmake -S fuzz -B build/fuzz -DCMAKE_CXX_COMPILER=clang++ && cmake --build build/fuzz -j2
#   build/fuzz/fuzz_observation -max_total_time=3600 build/fuzz/corpus/observation
cmake_minimum_required(VERSION 3.22)
project(corral_fuzz VERSION 0.1.0 LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang++ (-DCMAKE_CXX_COMPILER=clang++)")
endif()
set(ROOT ${CMAKE_CURRENT_SOURCE_DIR}/..)
set(san -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(-O1 -g -ffp-contract=off -fno-fast-math ${san})
add_link_options(${san})
add_compile_definitions(CORRAL_VERSION_STRING="${PROJECT_VERSION}")

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
find_program(FASTDDSGEN fastddsgen REQUIRED)

# The generated types, as in idl/CMakeLists.txt.
set(gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
set(gen_out ${gen}/corral.h ${gen}/corral.cxx ${gen}/corralPubSubTypes.h ${gen}/corralPubSubTypes.cxx)
add_custom_command(OUTPUT ${gen_out}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen}
  COMMAND ${FASTDDSGEN} -replace -d ${gen} ${ROOT}/idl/corral.idl
  DEPENDS ${ROOT}/idl/corral.idl COMMENT "fastddsgen corral.idl")

# Texts compiled in, as corral_embed in the top CMakeLists.txt.
set(embeds)
foreach(pair "decision/rules/default.rules;default_rules_text;corral::decision"
             "deploy/scenarios/paper-5.2.yaml;default_scenario_text;corral::scenario"
             "scenario/SCENARIO.md.in;reference_template_text;corral::scenario")
  list(GET pair 0 file)
  list(GET pair 1 fn)
  list(GET pair 2 ns)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/embed_${fn}.cpp)
  add_custom_command(OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${ROOT}/${file} -DOUT=${out} -DNAME=${fn} -DNAMESPACE=${ns}
            -P ${ROOT}/cmake/embed.cmake
    DEPENDS ${ROOT}/${file} ${ROOT}/cmake/embed.cmake)
  list(APPEND embeds ${out})
endforeach()

# The cores, the loader, the translators and the validation, instrumented.
file(GLOB core_src ${ROOT}/common/src/*.cpp ${ROOT}/world/src/*.cpp ${ROOT}/agents/src/*.cpp
     ${ROOT}/decision/src/*.cpp ${ROOT}/scenario/src/*.cpp)
add_library(fuzz_corral STATIC ${core_src} ${ROOT}/bus/src/validate.cpp ${ROOT}/bus/src/convert.cpp
            ${gen}/corral.cxx ${gen}/corralPubSubTypes.cxx ${embeds})
target_compile_options(fuzz_corral PRIVATE -fsanitize=fuzzer-no-link)
target_include_directories(fuzz_corral PUBLIC ${gen} ${ROOT}/common/include ${ROOT}/world/include
  ${ROOT}/agents/include ${ROOT}/decision/include ${ROOT}/scenario/include ${ROOT}/bus/include)
target_link_libraries(fuzz_corral PUBLIC Eigen3::Eigen yaml-cpp nlohmann_json::nlohmann_json fastrtps fastcdr)

foreach(t scenario observation command state decision)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(fuzz_${t} PRIVATE fuzz_corral)
endforeach()

# Seeds: samples as the processes send them, from a few ticks of the default scenario.
add_executable(fuzz_seeds seeds.cpp)
target_link_libraries(fuzz_seeds PRIVATE fuzz_corral)
