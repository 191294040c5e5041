# CPack post-build script: makes the -dbgsym package one that dpkg and lintian accept.
# CPack 3.25 writes absolute staging paths into its md5sums and gives it no documentation. As
# debhelper does, its usr/share/doc/voxsmith-dbgsym becomes a link to voxsmith's (whose package
# it depends on at the same version), and its Source field names voxsmith so that lintian, given
# both packages, checks them as one source's.
find_program(DPKG_DEB dpkg-deb REQUIRED)
foreach(package IN LISTS CPACK_PACKAGE_FILES)
    if(NOT package MATCHES "-dbgsym_[^/]*\\.ddeb$")
        continue()
    endif()
    set(root "${package}.root")
    file(REMOVE_RECURSE "${root}")
    execute_process(COMMAND ${DPKG_DEB} --raw-extract "${package}" "${root}" COMMAND_ERROR_IS_FATAL ANY)
    file(MAKE_DIRECTORY "${root}/usr/share/doc")
    file(CREATE_LINK voxsmith "${root}/usr/share/doc/voxsmith-dbgsym" SYMBOLIC)
    file(READ "${root}/DEBIAN/control" control)
    string(FIND "\n${control}" "\nSource:" has_source)
    if(has_source EQUAL -1)
        file(WRITE "${root}/DEBIAN/control" "Source: ${CPACK_PACKAGE_NAME}\n${control}")
    endif()
    file(GLOB_RECURSE files LIST_DIRECTORIES false FOLLOW_SYMLINKS false RELATIVE "${root}" "${root}/usr/lib/*")
    list(SORT files)
    set(md5sums "")
    foreach(f IN LISTS files)
        file(MD5 "${root}/${f}" sum)
        string(APPEND md5sums "${sum}  ${f}\n")
    endforeach()
    file(WRITE "${root}/DEBIAN/md5sums" "${md5sums}")
    execute_process(COMMAND ${DPKG_DEB} --root-owner-group -Zgzip --build "${root}" "${package}"
                    OUTPUT_QUIET COMMAND_ERROR_IS_FATAL ANY)
    file(REMOVE_RECURSE "${root}")
endforeach()
