# Packaging: CPack Debian package of the executables.
set(CPACK_PACKAGE_NAME voxsmith)
set(CPACK_PACKAGE_VENDOR "Voxsmith")
set(CPACK_PACKAGE_CONTACT "Voxsmith developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
set(CPACK_GENERATOR TGZ DEB)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
include(CPack)
