# `cmake --install` puts the libraries sim, io and optimize, their headers and a CMake
# package into the prefix; a project then writes
#   find_package(sepsim REQUIRED)
#   target_link_libraries(app PRIVATE sepsim::sepsim)
# (examples/cmake_consumer builds and runs a model so, in double and in Jets).
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(SEPSIM_INSTALL_INCLUDEDIR ${CMAKE_INSTALL_INCLUDEDIR}/sepsim)
set(SEPSIM_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/sepsim)

foreach(lib sim io optimize)
  target_include_directories(sepsim_${lib} INTERFACE $<INSTALL_INTERFACE:${SEPSIM_INSTALL_INCLUDEDIR}>)
  set_target_properties(sepsim_${lib} PROPERTIES EXPORT_NAME ${lib})
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/${lib}/ DESTINATION ${SEPSIM_INSTALL_INCLUDEDIR}/${lib}
          FILES_MATCHING PATTERN "*.h" PATTERN "*_test*" EXCLUDE)
endforeach()
# sepsim::sepsim: everything a program that builds and runs models needs.
add_library(sepsim_all INTERFACE)
target_link_libraries(sepsim_all INTERFACE sepsim_optimize sepsim_io sepsim_sim)
set_target_properties(sepsim_all PROPERTIES EXPORT_NAME sepsim)
set_target_properties(sepsim_options PROPERTIES EXPORT_NAME options)

install(TARGETS sepsim_sim sepsim_io sepsim_optimize sepsim_all sepsim_options EXPORT sepsimTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(EXPORT sepsimTargets NAMESPACE sepsim:: DESTINATION ${SEPSIM_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/sepsimConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/sepsimConfig.cmake
                              INSTALL_DESTINATION ${SEPSIM_INSTALL_CMAKEDIR})
write_basic_package_version_file(${PROJECT_BINARY_DIR}/sepsimConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/sepsimConfig.cmake ${PROJECT_BINARY_DIR}/sepsimConfigVersion.cmake
        DESTINATION ${SEPSIM_INSTALL_CMAKEDIR})
