# The library as others use it: the public header <ribbonlap/ribbonlap.h>, in the build tree and installed,
# the CMake package (find_package(ribbonlap)) and a pkg-config file.
# Included from the root CMakeLists.txt after the modules (it needs ribbonlap_lib).

# Build tree: <build>/include/ribbonlap/ribbonlap.h, configured by the root CMakeLists.txt from
# sim/ribbonlap.h.in, is the one public header; the modules' headers are internal and not installed.
set(RBL_ALL_PUBLIC_HEADERS ${RBL_PUBLIC_INCLUDE_DIR}/ribbonlap/ribbonlap.h)
set(RBL_STAGED_INCLUDE_DIR ${RBL_PUBLIC_INCLUDE_DIR}/ribbonlap)

# Installed tree: lib/libribbonlap.so*, include/ribbonlap/*.h, lib/cmake/ribbonlap/, lib/pkgconfig/ribbonlap.pc.
install(TARGETS ribbonlap_lib EXPORT ribbonlapTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES ${RBL_ALL_PUBLIC_HEADERS} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/ribbonlap)
install(EXPORT ribbonlapTargets NAMESPACE ribbonlap:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ribbonlap)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/ribbonlapConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/ribbonlapConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ribbonlap)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/ribbonlapConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${PROJECT_BINARY_DIR}/ribbonlapConfig.cmake ${PROJECT_BINARY_DIR}/ribbonlapConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/ribbonlap)

# pkg-config: the prefix is found relative to the .pc file itself (${pcfiledir}), so the file is right
# wherever the tree is installed (cmake --install --prefix), not only at CMAKE_INSTALL_PREFIX.
if(IS_ABSOLUTE "${CMAKE_INSTALL_LIBDIR}" OR IS_ABSOLUTE "${CMAKE_INSTALL_INCLUDEDIR}")
  set(RBL_PC_PREFIX "${CMAKE_INSTALL_PREFIX}")
  set(RBL_PC_LIBDIR "${CMAKE_INSTALL_FULL_LIBDIR}")
  set(RBL_PC_INCLUDEDIR "${CMAKE_INSTALL_FULL_INCLUDEDIR}")
else()
  file(RELATIVE_PATH rbl_pc_up "/prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig" "/prefix")
  string(REGEX REPLACE "/$" "" rbl_pc_up "${rbl_pc_up}")
  set(RBL_PC_PREFIX "\${pcfiledir}/${rbl_pc_up}")
  set(RBL_PC_LIBDIR "\${prefix}/${CMAKE_INSTALL_LIBDIR}")
  set(RBL_PC_INCLUDEDIR "\${prefix}/${CMAKE_INSTALL_INCLUDEDIR}")
endif()
configure_file(${PROJECT_SOURCE_DIR}/cmake/ribbonlap.pc.in ${PROJECT_BINARY_DIR}/ribbonlap.pc @ONLY)
install(FILES ${PROJECT_BINARY_DIR}/ribbonlap.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
