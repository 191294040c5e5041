# Packaging: desktop entry, AppStream metainfo, icon, and CPack (.deb and .tar.gz).
include(GNUInstallDirs)
install(FILES org.voxsmith.Voxsmith.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES org.voxsmith.Voxsmith.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
install(FILES ${PROJECT_SOURCE_DIR}/resources/icons/voxsmith.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps RENAME org.voxsmith.Voxsmith.svg)

set(CPACK_PACKAGE_NAME voxsmith)
set(CPACK_PACKAGE_VENDOR "Voxsmith")
set(CPACK_PACKAGE_CONTACT "Voxsmith developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_GENERATOR TGZ DEB)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
include(CPack)
