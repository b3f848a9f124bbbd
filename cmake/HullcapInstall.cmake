# Install rules (GNUInstallDirs) and the Debian package (CPack), docs/user-guide.md "Install".
#
#   cmake --install build --prefix P      P/bin/hullcap, P/share/hullcap/rigs/*.json,
#                                         P/share/hullcap/python/ (the reader), P/share/doc/hullcap/,
#                                         P/lib/hullcap/hullcap_video_io.so (video files: capture/video_file.h)
#   cd build && cpack -G DEB              packages/hullcap_<version>_<arch>.deb
# (README.md, "Install").
#
# Everything the studio needs at run time is in the component "Runtime"; the package holds only that
# component, so nothing of the tests, benchmarks or fuzzers can end up in it.
include(GNUInstallDirs)

set(HULLCAP_INSTALL_DATADIR ${CMAKE_INSTALL_DATADIR}/hullcap)  # must match app_data_dir.cpp's lookup

install(TARGETS hullcap RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT Runtime)

# The rig presets, found by name (`--rig studio16`) through <bin>/../share/hullcap/rigs.
file(GLOB HULLCAP_RIG_PRESETS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/rigs/*.json)
install(FILES ${HULLCAP_RIG_PRESETS} DESTINATION ${HULLCAP_INSTALL_DATADIR}/rigs COMPONENT Runtime)

# The Python reader and its example (docs/python.md): PYTHONPATH=<prefix>/share/hullcap/python.
install(DIRECTORY ${PROJECT_SOURCE_DIR}/python/ DESTINATION ${HULLCAP_INSTALL_DATADIR}/python COMPONENT Runtime
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)

# A Blender add-on, when the source tree has one: installed whole under share/hullcap/blender/.
set(HULLCAP_BLENDER_ADDON_DIR ${PROJECT_SOURCE_DIR}/blender)
if(IS_DIRECTORY ${HULLCAP_BLENDER_ADDON_DIR})
  install(DIRECTORY ${HULLCAP_BLENDER_ADDON_DIR}/ DESTINATION ${HULLCAP_INSTALL_DATADIR}/blender COMPONENT Runtime
          PATTERN "__pycache__" EXCLUDE PATTERN "*.pyc" EXCLUDE)
endif()

# Documentation: the README, licence and notices at the top, docs/ beside them (their links stay valid).
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/THIRD_PARTY_NOTICES.md
        DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT Runtime)
# Debian's place for the licence of a package (/usr/share/doc/<package>/copyright).
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME copyright COMPONENT Runtime)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR}/docs COMPONENT Runtime
        FILES_MATCHING PATTERN "*.md")

# ---- Debian package -------------------------------------------------------------------------------
set(HULLCAP_PACKAGE_MAINTAINER "hullcap maintainers <maintainers@hullcap.invalid>"
    CACHE STRING "Maintainer field of the Debian package")
set(CPACK_PACKAGE_NAME ${PROJECT_NAME})
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "the hullcap authors")
set(CPACK_PACKAGE_CONTACT ${HULLCAP_PACKAGE_MAINTAINER})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY ${PROJECT_DESCRIPTION})
set(CPACK_PACKAGE_DESCRIPTION
    "Sixteen GigE Vision cameras (Aravis) film a performer in a blue-screen studio; chroma-key \
silhouettes feed a voxel shape-from-silhouette carver; a personal body template is built from a \
scan; a hierarchical rotation-only ICP tracks it through every frame; the joint angles are exported \
as BVH, CSV and JSON. Includes a simulated studio with ground truth, so it runs without cameras.")
set(CPACK_RESOURCE_FILE_LICENSE ${PROJECT_SOURCE_DIR}/LICENSE)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
# Only the Runtime component, installed as one package.
set(CPACK_INSTALL_CMAKE_PROJECTS "${PROJECT_BINARY_DIR};${PROJECT_NAME};Runtime;/")
set(CPACK_GENERATOR DEB)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # hullcap_<version>_<arch>.deb
set(CPACK_DEBIAN_PACKAGE_MAINTAINER ${HULLCAP_PACKAGE_MAINTAINER})
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(HULLCAP_PACKAGE_HOMEPAGE "" CACHE STRING "Homepage field of the Debian package (none when empty)")
if(HULLCAP_PACKAGE_HOMEPAGE)
  set(CPACK_DEBIAN_PACKAGE_HOMEPAGE ${HULLCAP_PACKAGE_HOMEPAGE})
endif()
# The shared libraries' packages, found by dpkg-shlibdeps (dpkg-dev, file), plus the programs
# hullcap runs: Xvfb for `hullcap report` without a display.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "xvfb")
# mpirun, for `hullcap batch` across machines; NumPy and Matplotlib for the Python reader.
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-numpy, python3-matplotlib")
if(HULLCAP_WITH_MPI)
  string(APPEND CPACK_DEBIAN_PACKAGE_SUGGESTS ", openmpi-bin")
endif()
# Scratch files of cpack stay in the build folder.
set(CPACK_PACKAGE_DIRECTORY ${PROJECT_BINARY_DIR}/packages)
include(CPack)
