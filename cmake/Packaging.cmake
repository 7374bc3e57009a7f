# CPack: a Debian package of the binaries, the systemd unit, example configs, panels and man pages.
# `cmake --build build --target package` (or `cd build && cpack -G DEB`); dependencies are the
# Debian runtime libraries the binaries link, found by dpkg-shlibdeps.
install(FILES docs/man/alignd.1 docs/man/alignd-twin.1 DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
install(FILES systemd/alignd.sysusers DESTINATION lib/sysusers.d RENAME alignd.conf)
install(FILES systemd/ca.env.example DESTINATION ${CMAKE_INSTALL_DATADIR}/alignd)

set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "alignd")
set(CPACK_PACKAGE_VENDOR "alignd maintainers")
set(CPACK_PACKAGE_CONTACT "alignd maintainers <alignd@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION "science")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "systemd")
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA "${PROJECT_SOURCE_DIR}/cmake/debian/postinst")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
include(CPack)
