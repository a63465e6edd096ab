# SPDX-License-Identifier: Apache-2.0
# The layering the build enforces (docs/ARCHITECTURE.md "Layers"): each pure core may link
# only Eigen and the cores listed for it; none links Fast DDS, yaml-cpp, the bus, the IDL,
# the scenario loader or any other library above the cores. Checked at configure time on
# the direct links of every core (what a core reaches through another is that one's check).

set(CORRAL_CORE_ALLOWED_corral_common_core "")
set(CORRAL_CORE_ALLOWED_corral_world_core corral_common_core)
set(CORRAL_CORE_ALLOWED_corral_decision_core corral_common_core)
set(CORRAL_CORE_ALLOWED_corral_agents_core corral_common_core corral_decision_core)
set(CORRAL_CORE_ALLOWED_corral_eval_core corral_common_core corral_world_core corral_decision_core)
set(CORRAL_CORES corral_common_core corral_world_core corral_decision_core corral_agents_core
    corral_eval_core)

function(corral_check_layering)
  foreach(core ${CORRAL_CORES})
    get_target_property(direct ${core} LINK_LIBRARIES)
    get_target_property(iface ${core} INTERFACE_LINK_LIBRARIES)
    set(libs)
    foreach(l ${direct} ${iface})
      if(l AND NOT l MATCHES "NOTFOUND$")
        list(APPEND libs ${l})
      endif()
    endforeach()
    foreach(l ${libs})
      string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" l "${l}")
      # "::@(...)" marks links made from another directory: not libraries.
      if(l STREQUAL "Eigen3::Eigen" OR l MATCHES "^::@")
        continue()
      endif()
      list(FIND CORRAL_CORE_ALLOWED_${core} "${l}" at)
      if(at LESS 0)
        message(FATAL_ERROR
          "corral layering: ${core} links ${l}. A core links only Eigen and "
          "[${CORRAL_CORE_ALLOWED_${core}}] (cmake/layering.cmake, docs/ARCHITECTURE.md): "
          "Fast DDS, yaml-cpp and everything above the cores stay out of them.")
      endif()
    endforeach()
  endforeach()
endfunction()
