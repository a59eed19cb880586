# Install layout and the Debian package (cpack -G DEB in the build dir).
# The two executables install themselves (app/cli, app/gui); this adds the
# shared data, desktop integration, man pages and package documents.

set(FACETRANSFER_HOMEPAGE "https://facetransfer.facetransfer.example" CACHE STRING
  "Project homepage: the package's Homepage, AppStream's homepage and screenshot base URL")
set(FACETRANSFER_MAINTAINER "FaceTransfer maintainers <maintainers@users.noreply.facetransfer.example>"
  CACHE STRING "Maintainer field of the Debian package and its changelog")

# The package installs under /usr whatever CMAKE_INSTALL_PREFIX says.
set(FT_PACKAGE_PREFIX /usr)
set(FT_INSTALL_DATADIR ${FT_PACKAGE_PREFIX}/${CMAKE_INSTALL_DATADIR}/facetransfer)
set(FT_DOCDIR ${CMAKE_INSTALL_DATADIR}/doc/facetransfer)

# Dates come from the last commit, not the clock, so rebuilding the same
# commit gives the same man pages, changelog and metainfo.
set(FT_RELEASE_EPOCH "")
if(GIT_FOUND AND EXISTS ${CMAKE_SOURCE_DIR}/.git)
  execute_process(COMMAND ${GIT_EXECUTABLE} log -1 --format=%ct
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE FT_RELEASE_EPOCH
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
endif()
if(NOT FT_RELEASE_EPOCH)
  string(TIMESTAMP FT_RELEASE_EPOCH "%s" UTC)
endif()
# string(TIMESTAMP) formats SOURCE_DATE_EPOCH when it is set.
set(ENV{SOURCE_DATE_EPOCH} ${FT_RELEASE_EPOCH})
string(TIMESTAMP FT_RELEASE_DATE "%Y-%m-%d" UTC)
string(TIMESTAMP FT_RELEASE_DATE_RFC2822 "%a, %d %b %Y %H:%M:%S +0000" UTC)
unset(ENV{SOURCE_DATE_EPOCH})

find_program(GZIP_EXECUTABLE gzip REQUIRED)
set(FT_GENERATED)

# --- Shared data: the demo (a project, its meshes, a timeline and a Live Link
# take to import as a base animation) and the
# landmark reference picture. The app draws the picture from its qrc; the
# copy on disk is for users who want to print it.
install(DIRECTORY ${CMAKE_SOURCE_DIR}/data/demo DESTINATION ${CMAKE_INSTALL_DATADIR}/facetransfer
  PATTERN .gitattributes EXCLUDE)
install(FILES ${CMAKE_SOURCE_DIR}/data/demo.ftproj ${CMAKE_SOURCE_DIR}/data/demo-timeline.json
              ${CMAKE_SOURCE_DIR}/data/demo-take.csv
              ${CMAKE_SOURCE_DIR}/resources/landmarks_reference.svg
  DESTINATION ${CMAKE_INSTALL_DATADIR}/facetransfer)

# --- Man pages, gzipped with -n (no name or time stamp) as lintian wants.
# Writes ${file}.gz beside ${file}.
function(ft_gzip file)
  add_custom_command(OUTPUT ${file}.gz
    COMMAND ${GZIP_EXECUTABLE} -n -9 -k -f ${file}
    DEPENDS ${file} VERBATIM)
endfunction()

# The CLI's page comes from its --help, so it cannot drift from the options.
find_program(HELP2MAN_EXECUTABLE help2man)
if(HELP2MAN_EXECUTABLE)
  set(man ${CMAKE_CURRENT_BINARY_DIR}/facetransfer.1)
  add_custom_command(OUTPUT ${man}
    COMMAND ${CMAKE_COMMAND} -E env SOURCE_DATE_EPOCH=${FT_RELEASE_EPOCH}
            ${HELP2MAN_EXECUTABLE} --no-info --section=1 --locale=C.UTF-8
            "--name=transfer facial expressions between face meshes"
            --include=${CMAKE_CURRENT_SOURCE_DIR}/facetransfer.h2m
            --output=${man} $<TARGET_FILE:facetransfer>
    DEPENDS facetransfer ${CMAKE_CURRENT_SOURCE_DIR}/facetransfer.h2m VERBATIM)
  ft_gzip(${man})
  install(FILES ${man}.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  list(APPEND FT_GENERATED ${man}.gz)
else()
  message(WARNING "help2man not found: the package will have no facetransfer(1) man page "
                  "(scripts/install-deps.sh installs it)")
endif()

# --- Package documents (lintian requires copyright and changelog).
configure_file(changelog.in ${CMAKE_CURRENT_BINARY_DIR}/changelog @ONLY)
ft_gzip(${CMAKE_CURRENT_BINARY_DIR}/changelog)
list(APPEND FT_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz)
install(FILES copyright ${CMAKE_CURRENT_BINARY_DIR}/changelog.gz DESTINATION ${FT_DOCDIR})

# --- Desktop integration, only when the app is built.
if(TARGET FaceTransfer)
  configure_file(FaceTransfer.1.in ${CMAKE_CURRENT_BINARY_DIR}/FaceTransfer.1 @ONLY)
  ft_gzip(${CMAKE_CURRENT_BINARY_DIR}/FaceTransfer.1)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/FaceTransfer.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
  list(APPEND FT_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/FaceTransfer.1.gz)

  configure_file(facetransfer.desktop.in ${CMAKE_CURRENT_BINARY_DIR}/${FACETRANSFER_APP_ID}.desktop @ONLY)
  configure_file(facetransfer.metainfo.xml.in ${CMAKE_CURRENT_BINARY_DIR}/${FACETRANSFER_APP_ID}.metainfo.xml @ONLY)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${FACETRANSFER_APP_ID}.desktop
    DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/${FACETRANSFER_APP_ID}.metainfo.xml
    DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo)
  install(FILES facetransfer-mime.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/mime/packages
    RENAME ${FACETRANSFER_APP_ID}.xml)

  # Icons: the hand-drawn SVG, plus PNGs rendered from it for desktops and
  # menus that want fixed sizes.
  set(svg ${CMAKE_SOURCE_DIR}/resources/icons/facetransfer.svg)
  install(FILES ${svg} DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps
    RENAME ${FACETRANSFER_APP_ID}.svg)
  find_program(RSVG_CONVERT_EXECUTABLE rsvg-convert)
  if(RSVG_CONVERT_EXECUTABLE)
    foreach(size 16 32 48 64 128 256)
      set(png ${CMAKE_CURRENT_BINARY_DIR}/icons/${size}x${size}/${FACETRANSFER_APP_ID}.png)
      add_custom_command(OUTPUT ${png}
        COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/icons/${size}x${size}
        COMMAND ${RSVG_CONVERT_EXECUTABLE} --width=${size} --height=${size} --output=${png} ${svg}
        DEPENDS ${svg} VERBATIM)
      install(FILES ${png} DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/${size}x${size}/apps)
      list(APPEND FT_GENERATED ${png})
    endforeach()
  else()
    message(WARNING "rsvg-convert not found: only the scalable icon will be installed "
                    "(scripts/install-deps.sh installs librsvg2-bin)")
  endif()
endif()

add_custom_target(facetransfer_packaging_files ALL DEPENDS ${FT_GENERATED})

# --- CPack: one Debian package, facetransfer_<version>_<arch>.deb.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME facetransfer)
set(CPACK_PACKAGE_VENDOR "FaceTransfer developers")
set(CPACK_PACKAGE_VERSION ${FACETRANSFER_VERSION_STRING})
set(CPACK_PACKAGE_CONTACT ${FACETRANSFER_MAINTAINER})
set(CPACK_PACKAGING_INSTALL_PREFIX ${FT_PACKAGE_PREFIX})
set(CPACK_STRIP_FILES ON)
set(CPACK_INSTALL_DEFAULT_DIRECTORY_PERMISSIONS
  OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "transfer facial expressions between face meshes")
# The synopsis is the summary above; this is the extended description.
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION "FaceTransfer carries facial expressions and animations from a base face
model (blendshapes or keyframes) to any target face mesh, whatever its
topology, vertex count, vertex order, units or placement. Two scale points
and fourteen landmarks on each model drive geodesic regions and a dense
vertex correspondence; every pose or frame is written with the target's own
vertices, polygons and UVs.
.
This package contains the desktop app (FaceTransfer), the command-line tool
(facetransfer) and a synthetic demo head.")
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_VERSION ${FACETRANSFER_VERSION_STRING})
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${FACETRANSFER_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_PACKAGE_HOMEPAGE ${FACETRANSFER_HOMEPAGE})
# Depends from the ELF files' needs (dpkg-shlibdeps): runtime libraries only.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
include(CPack)
