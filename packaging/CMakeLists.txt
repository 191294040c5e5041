# Packaging: desktop entry, AppStream metainfo, MIME types, icon, manual pages, the Debian
# changelog and copyright, and CPack (.deb with a -dbgsym package, and .tar.gz).
# tests/install-test.sh builds the .deb and checks it as a distribution would (lintian).

set(VOXSMITH_CONTACT "Voxsmith developers <developers@voxsmith.org>" CACHE STRING
    "Maintainer of the package: a name and an address, as Debian's Maintainer field wants them")

# --- Release notes: CHANGELOG.md is their one source -------------------------------------------
set(changelog_md ${PROJECT_SOURCE_DIR}/CHANGELOG.md)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${changelog_md})
file(READ ${changelog_md} text)
string(REPLACE ";" "<semicolon>" text "${text}")
string(REPLACE "\n" ";" lines "${text}")
set(releases "")
set(current "")
foreach(line IN LISTS lines)
    if(line MATCHES "^## ([0-9][0-9A-Za-z.+~]*) \\(([0-9][0-9][0-9][0-9])-([0-9][0-9])-([0-9][0-9])\\)$")
        set(current ${CMAKE_MATCH_1})
        list(APPEND releases ${current})
        set(year_${current} ${CMAKE_MATCH_2})
        math(EXPR month_${current} "${CMAKE_MATCH_3}")
        math(EXPR day_${current} "${CMAKE_MATCH_4}")
        set(items_${current} "")
    elseif(line MATCHES "^## ")
        message(FATAL_ERROR "CHANGELOG.md: '${line}' is not '## VERSION (YYYY-MM-DD)'")
    elseif(current AND line MATCHES "^- (.+)$")
        list(APPEND items_${current} "${CMAKE_MATCH_1}")
    elseif(current AND line MATCHES "^  +([^ ].*)$")
        list(POP_BACK items_${current} last)
        list(APPEND items_${current} "${last}\n${CMAKE_MATCH_1}")
    elseif(current AND NOT line STREQUAL "")
        message(FATAL_ERROR "CHANGELOG.md: in ${current}, '${line}' is neither an item ('- ') nor its continuation")
    endif()
endforeach()
list(GET releases 0 newest)
if(NOT newest STREQUAL PROJECT_VERSION)
    message(FATAL_ERROR "CHANGELOG.md's newest release is ${newest}, the project is ${PROJECT_VERSION}: add its notes")
endif()

# Days since 1970-01-01 of a civil date (Howard Hinnant's days_from_civil), and its weekday.
function(days_from_civil y m d out)
    if(m LESS_EQUAL 2)
        math(EXPR y "${y} - 1")
    endif()
    math(EXPR era "${y} / 400")
    math(EXPR yoe "${y} - ${era} * 400")
    if(m GREATER 2)
        math(EXPR mp "${m} - 3")
    else()
        math(EXPR mp "${m} + 9")
    endif()
    math(EXPR doy "(153 * ${mp} + 2) / 5 + ${d} - 1")
    math(EXPR doe "${yoe} * 365 + ${yoe} / 4 - ${yoe} / 100 + ${doy}")
    math(EXPR days "${era} * 146097 + ${doe} - 719468")
    set(${out} ${days} PARENT_SCOPE)
endfunction()

set(weekdays Thu Fri Sat Sun Mon Tue Wed) # 1970-01-01 was a Thursday
set(months Jan Feb Mar Apr May Jun Jul Aug Sep Oct Nov Dec)
set(debian_changelog "")
set(appstream_releases "")
foreach(v IN LISTS releases)
    days_from_civil(${year_${v}} ${month_${v}} ${day_${v}} days)
    math(EXPR wd "${days} % 7")
    list(GET weekdays ${wd} weekday)
    math(EXPR mi "${month_${v}} - 1")
    list(GET months ${mi} month)
    if(day_${v} LESS 10)
        set(dd "0${day_${v}}")
    else()
        set(dd "${day_${v}}")
    endif()
    if(month_${v} LESS 10)
        set(mm "0${month_${v}}")
    else()
        set(mm "${month_${v}}")
    endif()
    if(v STREQUAL newest)
        math(EXPR VOXSMITH_RELEASE_EPOCH "${days} * 86400")
    endif()
    string(APPEND debian_changelog "voxsmith (${v}) unstable; urgency=medium\n\n")
    string(APPEND appstream_releases "    <release version=\"${v}\" date=\"${year_${v}}-${mm}-${dd}\">\n      <description>\n        <ul>\n")
    foreach(item IN LISTS items_${v})
        string(REPLACE "<semicolon>" ";" item "${item}")
        string(REPLACE "\n" "\n    " deb "${item}")
        string(APPEND debian_changelog "  * ${deb}\n")
        string(REPLACE "\n" " " xml "${item}")
        string(REPLACE "&" "&amp;" xml "${xml}")
        string(REPLACE "<" "&lt;" xml "${xml}")
        string(REPLACE ">" "&gt;" xml "${xml}")
        string(APPEND appstream_releases "          <li>${xml}</li>\n")
    endforeach()
    string(APPEND debian_changelog "\n -- ${VOXSMITH_CONTACT}  ${weekday}, ${dd} ${month} ${year_${v}} 00:00:00 +0000\n\n")
    string(APPEND appstream_releases "        </ul>\n      </description>\n    </release>\n")
endforeach()
string(STRIP "${appstream_releases}" VOXSMITH_APPSTREAM_RELEASES)
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/changelog CONTENT "${debian_changelog}")
configure_file(org.voxsmith.Voxsmith.metainfo.xml.in ${CMAKE_CURRENT_BINARY_DIR}/org.voxsmith.Voxsmith.metainfo.xml @ONLY)

# gzip -n: no name or time stamp in the archive, so that the package is reproducible.
find_program(GZIP_PROGRAM gzip REQUIRED)
add_custom_command(OUTPUT changelog.gz
    COMMAND ${GZIP_PROGRAM} -9nkf changelog
    DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/changelog
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} VERBATIM)

# --- Manual pages, from the programs' own --help, so that they cannot drift ---------------------
# help2man runs each program's --help (it answers without a display) and adds the sections of
# <program>.h2m; the page is named after the program's file. SOURCE_DATE_EPOCH dates the page by the release, not the build.
find_program(HELP2MAN_PROGRAM help2man)
set(manpages "")
if(HELP2MAN_PROGRAM)
    set(name_voxsmith "turn triangle meshes into voxels, inspect, edit and export them")
    set(name_voxsmith-cli "convert triangle meshes and voxel files without a display")
    foreach(program voxsmith voxsmith-cli)
        add_custom_command(OUTPUT ${program}.1.gz
            COMMAND ${CMAKE_COMMAND} -E env SOURCE_DATE_EPOCH=${VOXSMITH_RELEASE_EPOCH} LC_ALL=C.UTF-8
                ${HELP2MAN_PROGRAM} --no-info --section=1 "--name=${name_${program}}"
                --version-string=${PROJECT_VERSION}
                --include=${CMAKE_CURRENT_SOURCE_DIR}/${program}.h2m --output=${program}.1
                $<TARGET_FILE:${program}>
            COMMAND ${GZIP_PROGRAM} -9nf ${program}.1
            DEPENDS ${program} ${CMAKE_CURRENT_SOURCE_DIR}/${program}.h2m
            WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR} VERBATIM)
        list(APPEND manpages ${CMAKE_CURRENT_BINARY_DIR}/${program}.1.gz)
    endforeach()
    install(FILES ${manpages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
    message(WARNING "help2man not found: no manual pages (./dev.sh installs it)")
endif()
add_custom_target(packaging_files ALL DEPENDS ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz ${manpages})

# --- What is installed --------------------------------------------------------------------------
install(FILES org.voxsmith.Voxsmith.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/org.voxsmith.Voxsmith.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
# The file types the system does not know yet (.vdb, .vox, .binvox, .ply, ...); shared-mime-info's
# trigger adds them to the database when the package is installed.
install(FILES org.voxsmith.Voxsmith.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages)
install(FILES ${PROJECT_SOURCE_DIR}/resources/icons/voxsmith.svg
        DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps RENAME org.voxsmith.Voxsmith.svg)
install(FILES copyright ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/voxsmith)

# --- CPack --------------------------------------------------------------------------------------
set(CPACK_PACKAGE_NAME voxsmith)
set(CPACK_PACKAGE_VENDOR "Voxsmith")
set(CPACK_PACKAGE_CONTACT "${VOXSMITH_CONTACT}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "${PROJECT_DESCRIPTION}")
# The extended description: paragraphs separated by an empty line (CPack writes it as " .").
set(CPACK_PACKAGE_DESCRIPTION "Voxsmith voxelizes triangle meshes of any format that assimp reads (OBJ, PLY,
STL, glTF, FBX, Collada and more) on the GPU, with conservative rasterization
in hardware or in software, and gives the same voxels as its exact CPU
reference. Colours and normals are averaged from the mesh and its textures;
the inside can be filled solid.

The desktop editor shows the voxels in a 3D view and three linked slice views,
inspects any voxel, and repairs and paints them with undoable tools. Documents
are saved as OpenVDB files. Exports go to OpenVDB (fog volume or level set),
NanoVDB, MagicaVoxel .vox, binvox and voxel meshes (OBJ, PLY, glTF, STL).

voxsmith-cli does the same conversions without a display, one mesh or a batch.")
set(CPACK_GENERATOR TGZ DEB)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# OpenGL needs a driver (Mesa's software one at least); the image plugins read TGA and other
# textures that Qt does not read by itself.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "libgl1-mesa-dri, qt6-image-formats-plugins, libqt6svg6")
# Stripped binaries; their debug symbols go to voxsmith-dbgsym (a .ddeb, by build id).
set(CPACK_DEBIAN_DEBUGINFO_PACKAGE ON)
# As Debian's dh_strip does, the compilers' .comment section goes too (lintian: unneeded section).
find_program(OBJCOPY_PROGRAM objcopy REQUIRED)
set(CPACK_OBJCOPY_EXECUTABLE ${OBJCOPY_PROGRAM} --remove-section=.comment)
set(CPACK_POST_BUILD_SCRIPTS ${CMAKE_CURRENT_SOURCE_DIR}/fix-dbgsym.cmake)
include(CPack)
