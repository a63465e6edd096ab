# SPDX-License-Identifier: Apache-2.0
# What is installed (`cmake --install build --prefix P`) and packaged
# (`cmake --build build --target package`: corral_VERSION_ARCH.deb and
# corral-dbgsym_VERSION_ARCH.deb), docs/DEPLOY.md. Two components:
#   corral  bin/corral stripped (a .gnu_debuglink), the man page, share/corral/{dds,
#           plot,scenarios,systemd}, the systemd units, share/doc/corral;
#   dbgsym  lib/debug/.build-id/XX/YYYY.debug, the binary's debug info.
# The binary's components come from cmake/install.cmake.
# The man page: every command's --help (cmake/manpage.cmake), made after each link.
set(corral_man "${PROJECT_BINARY_DIR}/man/corral.1")
add_custom_command(OUTPUT "${corral_man}" "${corral_man}.gz"
  COMMAND "${CMAKE_COMMAND}" "-DCORRAL=$<TARGET_FILE:corral>" "-DOUT=${corral_man}"
          "-DVERSION=${PROJECT_VERSION}" -P "${PROJECT_SOURCE_DIR}/cmake/manpage.cmake"
  DEPENDS corral "${PROJECT_SOURCE_DIR}/cmake/manpage.cmake"
  COMMENT "Man page corral.1 from corral --help")
add_custom_target(corral_man ALL DEPENDS "${corral_man}.gz")
install(FILES "${corral_man}.gz" DESTINATION "${CMAKE_INSTALL_MANDIR}/man1" COMPONENT corral)

# Data that the binary finds in <exe dir>/../share/corral (cli/out_dir.cpp share_file);
# the plot scripts and the discovery server's profile are installed by tools/record.
file(GLOB corral_dds_profiles "${PROJECT_SOURCE_DIR}/deploy/dds/*.xml")
install(FILES ${corral_dds_profiles} DESTINATION "${CMAKE_INSTALL_DATADIR}/corral/dds"
        COMPONENT corral)
file(GLOB corral_scenarios "${PROJECT_SOURCE_DIR}/deploy/scenarios/*.yaml")
install(FILES ${corral_scenarios} DESTINATION "${CMAKE_INSTALL_DATADIR}/corral/scenarios"
        COMPONENT corral)
# The systemd units where systemd looks (/usr/lib/systemd/system for the package),
# and the settings file they read, to copy to /etc/corral/corral.env.
file(GLOB corral_units "${PROJECT_SOURCE_DIR}/deploy/systemd/*.service")
install(FILES ${corral_units} DESTINATION "lib/systemd/system" COMPONENT corral)
install(FILES "${PROJECT_SOURCE_DIR}/deploy/systemd/corral.env.example"
        DESTINATION "${CMAKE_INSTALL_DATADIR}/corral/systemd" COMPONENT corral)
install(FILES "${PROJECT_SOURCE_DIR}/docs/DEPLOY.md" "${PROJECT_SOURCE_DIR}/README.md"
        DESTINATION "${CMAKE_INSTALL_DOCDIR}" COMPONENT corral)
install(FILES "${PROJECT_SOURCE_DIR}/LICENSE" DESTINATION "${CMAKE_INSTALL_DOCDIR}"
        RENAME copyright COMPONENT corral)

# The Debian packages.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME corral)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "corral")
set(CPACK_PACKAGE_CONTACT "corral developers <corral@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "cooperative hunting by teams of simulated ground vehicles over Fast DDS")
set(CPACK_DEBIAN_CORRAL_DESCRIPTION "corral runs a team of simulated unmanned ground vehicles that \
encircle a moving target (the fuzzy-rule improved-APF strategy of Zhang et al. 2022 and \
baselines), one process per vehicle over Fast DDS, or in one process; in lockstep both give \
the same run bit for bit.")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL corral dbgsym)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_CORRAL_PACKAGE_NAME corral)
set(CPACK_DEBIAN_CORRAL_PACKAGE_SHLIBDEPS ON)
# Optional: the plots (corral plot, bench, sweep), `--discovery-server auto` (fastdds),
# `corral security init` (openssl).
set(CPACK_DEBIAN_CORRAL_PACKAGE_RECOMMENDS "python3, python3-matplotlib, fastdds-tools, openssl")
set(CPACK_DEBIAN_DBGSYM_PACKAGE_NAME corral-dbgsym)
set(CPACK_DEBIAN_DBGSYM_PACKAGE_SECTION debug)
set(CPACK_DEBIAN_DBGSYM_PACKAGE_DEPENDS "corral (= ${PROJECT_VERSION})")
set(CPACK_DEBIAN_DBGSYM_DESCRIPTION "The debug info of /usr/bin/corral, found by gdb through its build id.")
include(CPack)
