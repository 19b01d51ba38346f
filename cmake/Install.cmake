# Install rules and the Debian package (docs/DEPLOY.md). Included last by the top-level
# CMakeLists.txt, after every folder's targets exist.
#
#   cmake --install build --prefix /usr               # onto this machine (configs to /etc/mimic)
#   cd build && cpack -G DEB                          # mimic_VERSION_ARCH.deb
#
# What goes where (paths relative to the prefix, /usr in the package): the eight binaries and the
# mimic-hfo launcher in bin/,
# the mimic_hfo Python module in lib/python3/dist-packages/,
# the systemd units in lib/systemd/system/, the docs in share/doc/mimic/, and the example configs
# in /etc/mimic/ (absolute: systemd units and the daemons' --config name that folder; the package
# marks them as conffiles, so dpkg keeps an edited one on upgrade). Folders left out with
# MIMIC_SKIP_DIRS leave their binaries out of the install and the package.
include(GNUInstallDirs)

set(MIMIC_INSTALL_CONFIG_DIR "/etc/mimic" CACHE PATH
    "Where the example configs are installed (the systemd units read /etc/mimic)")

foreach(binary mimic-learner mimic-actor mimic-replay mimic-evaluator mimic-server mimic-keygen
               mimic-hfo-trainer mimic-hfo-npc)
  if(TARGET ${binary})
    install(TARGETS ${binary} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  endif()
endforeach()
# The HFO-style launcher (a Python 3 script), beside the binaries it starts.
if(TARGET mimic-hfo-trainer)
  install(PROGRAMS ${PROJECT_SOURCE_DIR}/hfo/mimic-hfo DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# The Python module, where Debian's python3 finds it (/usr/lib/python3/dist-packages).
if(TARGET mimic_hfo)
  install(TARGETS mimic_hfo LIBRARY DESTINATION lib/python3/dist-packages)
endif()

install(FILES
          ${PROJECT_SOURCE_DIR}/deploy/systemd/mimic-learner.service
          ${PROJECT_SOURCE_DIR}/deploy/systemd/mimic-actor@.service
          ${PROJECT_SOURCE_DIR}/deploy/systemd/mimic-evaluator.service
        DESTINATION lib/systemd/system)

set(MIMIC_CONFIG_FILES learner.toml actor.toml evaluator.toml)
foreach(config IN LISTS MIMIC_CONFIG_FILES)
  install(FILES ${PROJECT_SOURCE_DIR}/deploy/etc/mimic/${config}
          DESTINATION ${MIMIC_INSTALL_CONFIG_DIR})
endforeach()

# Every page of docs/ and the pictures they show.
file(GLOB MIMIC_DOCS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/docs/*.md ${PROJECT_SOURCE_DIR}/docs/*.svg)
install(FILES ${PROJECT_SOURCE_DIR}/README.md ${MIMIC_DOCS} DESTINATION ${CMAKE_INSTALL_DOCDIR})

# ---- CPack: one Debian package, "mimic" ----
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME mimic)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_VENDOR "mimic")
set(MIMIC_PACKAGE_MAINTAINER "mimic maintainers <mimic@localhost>" CACHE STRING
    "Maintainer: field of the Debian package")
set(CPACK_PACKAGE_CONTACT "${MIMIC_PACKAGE_MAINTAINER}")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "${MIMIC_PACKAGE_MAINTAINER}")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "imitation learning for RoboCup 2D Half Field Offense (actors, learner, evaluator)")
# The extended description (CPack indents each line; the summary above is the synopsis).
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
    "mimic learns soccer-playing policies in a parameterized action space by imitation:
mimic-actor daemons play a hand-coded teacher in an embedded simulator and stream
its tuples to mimic-learner, which trains the mimic network and publishes weight
snapshots that mimic-evaluator daemons play and score. Also mimic-server (an
rcssserver-compatible simulator), mimic-keygen (CURVE keys) and mimic-replay.
systemd units: mimic-learner, mimic-actor@ID, mimic-evaluator; configs in /etc/mimic.")
# The Python module needs Debian's python3 and numpy at run time; the daemons do not.
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "python3, python3-numpy")
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
# Runtime libraries from the binaries (dpkg-shlibdeps, in dpkg-dev); without it the list the
# binaries link on Debian 12. adduser for the postinst.
find_program(MIMIC_DPKG_SHLIBDEPS dpkg-shlibdeps)
if(MIMIC_DPKG_SHLIBDEPS)
  set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
  set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser")
else()
  set(CPACK_DEBIAN_PACKAGE_DEPENDS
      "adduser, libc6, libgcc-s1, libstdc++6, libzmq5, libprotobuf32, libspdlog1.10, libfmt9, zlib1g, libprometheus-cpp-core1.0, libprometheus-cpp-pull1.0")
endif()
# Maintainer scripts: postinst creates the mimic user, prerm stops the services on removal.
# conffiles: the example configs, kept when edited.
set(MIMIC_DEB_CONTROL_DIR ${PROJECT_BINARY_DIR}/deb-control)
set(MIMIC_CONFFILES "")
foreach(config IN LISTS MIMIC_CONFIG_FILES)
  string(APPEND MIMIC_CONFFILES "${MIMIC_INSTALL_CONFIG_DIR}/${config}\n")
endforeach()
file(WRITE ${MIMIC_DEB_CONTROL_DIR}/conffiles "${MIMIC_CONFFILES}")
# The scripts are read from deploy/debian/ when cpack runs; with strict permissions CPack gives
# them mode 0755 and conffiles 0644 in the package.
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
    ${MIMIC_DEB_CONTROL_DIR}/conffiles ${PROJECT_SOURCE_DIR}/deploy/debian/postinst
    ${PROJECT_SOURCE_DIR}/deploy/debian/prerm)
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
include(CPack)
