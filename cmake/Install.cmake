# Installation: the core libraries (model, ik, io, config: the robot description reader), their public
# headers and a CMake package (find_package(handarm CONFIG) -> handarm::model, handarm::ik, ...); the
# tools (bin/) and the LCM types jar (share/java/, where handarm-run spy looks for it).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(HANDARM_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/handarm)
install(TARGETS handarm_model handarm_ik handarm_io handarm_config EXPORT handarmTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
# The public headers: every header of model, ik and io, and the robot description's (not its YAML reader).
foreach(part model ik io)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/lib/handarm/${part} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/handarm
          FILES_MATCHING PATTERN "*.hpp")
endforeach()
install(FILES ${PROJECT_SOURCE_DIR}/lib/handarm/config/robot_config.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/handarm/config)
install(EXPORT handarmTargets NAMESPACE handarm:: DESTINATION ${HANDARM_CMAKE_DIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/handarmConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/handarmConfig.cmake
                              INSTALL_DESTINATION ${HANDARM_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/handarmConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/handarmConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/handarmConfigVersion.cmake
        DESTINATION ${HANDARM_CMAKE_DIR})

install(TARGETS handarm-kin handarm-finger-figures handarm-run handarm-logger handarm-plant handarm-ik handarm-supervisor
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(HANDARM_LCMTYPES_JAR)
  install(FILES ${HANDARM_LCMTYPES_JAR} DESTINATION ${CMAKE_INSTALL_DATADIR}/java)
endif()
install(PROGRAMS ${PROJECT_SOURCE_DIR}/tools/plot.py DESTINATION ${CMAKE_INSTALL_DATADIR}/handarm)
