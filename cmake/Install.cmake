# Install rules and the Debian package (deploy/README.md "Installing").
#
#   cmake --install build --prefix /opt/privflock      # any prefix, relocatable
#   cmake --build build --target package               # build/privflock_VERSION_amd64.deb (prefix /usr)
#
# Layout under PREFIX:
#   bin/                          flock-coordinator, flock-worker, flock-monitor, flock-sim, flock-disc,
#                                 flock-plot, flock-import-torch-weights (Python launchers, /usr/bin/python3)
#   share/privflock/python/       the Python code the launchers load (plot/, weights_format.py, ...)
#   share/privflock/experiments/  the example experiments (deploy/experiments)
#   share/privflock/security/     make-pki.sh (deploy/security): keys and signed documents of a secure cluster
#   share/doc/privflock/          README.md, deploy/README.md, docs/*.md
#   lib/systemd/system/           flock-worker@.service, flock-discovery.service (for this prefix)
#   CONFDIR                       worker.env, fastdds/*.xml: /etc/privflock for prefix /usr,
#                                 else PREFIX/etc/privflock (cmake/InstallConfigured.cmake)
# The units and worker.env are configured at install time for the prefix the
# install uses, so a build configured for one prefix installs correctly to another.

set(PRIVFLOCK_PROGRAMS flock-coordinator flock-worker flock-monitor flock-sim flock-disc flock-eval)
install(TARGETS ${PRIVFLOCK_PROGRAMS} RUNTIME DESTINATION bin)

# Python: launchers in bin/, code in share/privflock/python/ (each launcher
# looks beside itself first, as in the source tree, then in ../share/privflock/python).
install(PROGRAMS tools/flock-plot tools/flock-report DESTINATION bin)
install(PROGRAMS tools/import_torch_weights.py DESTINATION bin RENAME flock-import-torch-weights)
install(DIRECTORY tools/plot tools/reproduce DESTINATION share/privflock/python
        FILE_PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
        PATTERN __pycache__ EXCLUDE PATTERN "*.pyc" EXCLUDE)
install(FILES tools/weights_format.py tools/torch_reference.py DESTINATION share/privflock/python)

install(DIRECTORY deploy/experiments/ DESTINATION share/privflock/experiments FILES_MATCHING PATTERN "*.json")
# DDS Security: the PKI maker (deploy/README.md "A secure cluster"; needs the openssl command).
install(PROGRAMS deploy/security/make-pki.sh DESTINATION share/privflock/security)

install(FILES README.md DESTINATION share/doc/privflock)
install(FILES deploy/README.md DESTINATION share/doc/privflock/deploy)
install(DIRECTORY docs/ DESTINATION share/doc/privflock/docs FILES_MATCHING PATTERN "*.md")

# Units, worker.env and the Fast DDS profiles, for the install-time prefix.
install(CODE "set(PRIVFLOCK_SOURCE_DIR \"${PROJECT_SOURCE_DIR}\")
set(PRIVFLOCK_BINARY_DIR \"${PROJECT_BINARY_DIR}\")
include(\"${PROJECT_SOURCE_DIR}/cmake/InstallConfigured.cmake\")")

# ---- Debian package (CPack) -------------------------------------------------
# Prefix /usr (Debian packages do not install into /opt), so configuration
# lives in /etc/privflock, every file there a conffile.
file(STRINGS deploy/debian/changelog _changelog_head LIMIT_COUNT 1)
if(NOT _changelog_head MATCHES "^privflock \\(${PROJECT_VERSION}\\) ")
  message(WARNING "deploy/debian/changelog starts with '${_changelog_head}', not version ${PROJECT_VERSION}: "
                  "add an entry for ${PROJECT_VERSION} before `make package`")
endif()
# Debian's changelog and copyright, in the package's doc folder (installed by
# every install: harmless elsewhere). The changelog gzip -9n, as policy wants.
set(_deb_dir "${PROJECT_BINARY_DIR}/debian")
find_program(GZIP_EXECUTABLE gzip REQUIRED)
add_custom_command(OUTPUT "${_deb_dir}/changelog.gz"
  COMMAND ${CMAKE_COMMAND} -E make_directory "${_deb_dir}"
  COMMAND ${GZIP_EXECUTABLE} -9nc "${PROJECT_SOURCE_DIR}/deploy/debian/changelog" > "${_deb_dir}/changelog.gz"
  DEPENDS "${PROJECT_SOURCE_DIR}/deploy/debian/changelog"
  COMMENT "gzip deploy/debian/changelog")
add_custom_target(privflock_debian_changelog ALL DEPENDS "${_deb_dir}/changelog.gz")
install(FILES "${_deb_dir}/changelog.gz" deploy/debian/copyright DESTINATION share/doc/privflock)

# conffiles: everything InstallConfigured.cmake puts in /etc/privflock.
file(GLOB _profiles RELATIVE "${PROJECT_SOURCE_DIR}/deploy/fastdds" "${PROJECT_SOURCE_DIR}/deploy/fastdds/*.xml")
list(SORT _profiles)
set(_conffiles "/etc/privflock/worker.env\n")
foreach(_p IN LISTS _profiles)
  string(APPEND _conffiles "/etc/privflock/fastdds/${_p}\n")
endforeach()
file(WRITE "${_deb_dir}/conffiles" "${_conffiles}")
foreach(_script postinst prerm postrm)
  configure_file("deploy/debian/${_script}" "${_deb_dir}/${_script}" COPYONLY)
endforeach()

set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME privflock)
set(CPACK_PACKAGE_VERSION "${PROJECT_VERSION}")
set(CPACK_PACKAGE_VENDOR "privflock")
set(CPACK_PACKAGE_CONTACT "privflock maintainers <maintainers@users.noreply.privflock.example>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "private flocking co-optimisation cluster (GA + CNN adversary over Fast DDS)")
# The extended description (CPack indents each line and turns an empty line into " .").
set(CPACK_DEBIAN_PACKAGE_DESCRIPTION
"privflock searches for flocking controllers that hide which robot of a team
is the leader from an adversary that watches the team fly (Zheng et al.,
IEEE RA-L 2020). A genetic algorithm evolves the controllers, a CNN
discriminator tries to name the leader, and headless Bullet flights run on a
pool of workers over Fast DDS, reproducibly.

This package holds flock-coordinator, flock-worker, flock-monitor,
flock-sim, flock-disc and the Python tools flock-plot and
flock-import-torch-weights, the Fast DDS profiles and worker settings in
/etc/privflock, example experiments, and systemd units for workers and a
Discovery Server (installed, not enabled).")
# With CPACK_SET_DESTDIR the install runs with CMAKE_INSTALL_PREFIX =
# CPACK_INSTALL_PREFIX and DESTDIR = CPack's staging folder, so the
# install-time rules (cmake/InstallConfigured.cmake) see the real prefix /usr.
set(CPACK_INSTALL_PREFIX /usr)
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_SET_DESTDIR ON)
set(CPACK_STRIP_FILES TRUE)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_PRIORITY optional)
# Libraries: dpkg-shlibdeps finds the Debian packages of every shared library
# the binaries link (Fast DDS, Bullet, spdlog, ...). Beyond them: adduser for
# the maintainer scripts, Python and its libraries for flock-plot.
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "adduser, python3, python3-numpy, python3-matplotlib")
set(CPACK_DEBIAN_PACKAGE_RECOMMENDS "fastdds-tools")       # fast-discovery-server (flock-discovery.service)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS "python3-torch")         # flock-import-torch-weights
set(CPACK_DEBIAN_PACKAGE_CONTROL_EXTRA
  "${_deb_dir}/conffiles" "${_deb_dir}/postinst" "${_deb_dir}/prerm" "${_deb_dir}/postrm")
set(CPACK_DEBIAN_PACKAGE_CONTROL_STRICT_PERMISSION TRUE)
set(CPACK_DEBIAN_COMPRESSION_TYPE xz)
# The package is built from the build tree as it is; CPack's own staging
# folder is build/_CPack_Packages.
include(CPack)
