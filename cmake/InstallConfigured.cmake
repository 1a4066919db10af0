# Install-time part of cmake/Install.cmake: the files that name installed
# paths (systemd units, worker.env) are configured here, at install time, for
# the prefix the install actually uses, so `cmake --install build --prefix P`
# gives units for P whatever prefix the build was configured with; and the
# configuration files (worker.env, the Fast DDS profiles) go to the
# configuration folder of that prefix:
#
#   prefix /usr       -> /etc/privflock            (the Debian package)
#   any other prefix  -> PREFIX/etc/privflock      (e.g. /opt/privflock/etc/privflock)
#
# Expects PRIVFLOCK_SOURCE_DIR and PRIVFLOCK_BINARY_DIR (set by the install(CODE)
# that includes it); honours DESTDIR like every install rule.
set(_prefix "${CMAKE_INSTALL_PREFIX}")
string(REGEX REPLACE "/+$" "" _prefix "${_prefix}")
if(_prefix STREQUAL "/usr")
  set(PRIVFLOCK_CONFDIR "/etc/privflock")
else()
  set(PRIVFLOCK_CONFDIR "${_prefix}/etc/privflock")
endif()
set(PRIVFLOCK_BINDIR "${_prefix}/bin")
set(PRIVFLOCK_DATADIR "${_prefix}/share/privflock")
set(PRIVFLOCK_DOCDIR "${_prefix}/share/doc/privflock")
set(PRIVFLOCK_UNITDIR "${_prefix}/lib/systemd/system")

# Configured copies live in the build tree, one folder per prefix (an install
# to another prefix never sees stale files), then are installed from there.
string(MD5 _key "${_prefix}")
set(_stage "${PRIVFLOCK_BINARY_DIR}/install-configured/${_key}")
file(MAKE_DIRECTORY "${_stage}")
foreach(_unit flock-worker@.service flock-discovery.service)
  configure_file("${PRIVFLOCK_SOURCE_DIR}/deploy/systemd/${_unit}.in" "${_stage}/${_unit}" @ONLY)
endforeach()
configure_file("${PRIVFLOCK_SOURCE_DIR}/deploy/worker.env.in" "${_stage}/worker.env" @ONLY)

file(INSTALL DESTINATION "${PRIVFLOCK_UNITDIR}" TYPE FILE
     PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
     FILES "${_stage}/flock-worker@.service" "${_stage}/flock-discovery.service")
file(INSTALL DESTINATION "${PRIVFLOCK_CONFDIR}" TYPE FILE
     PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
     FILES "${_stage}/worker.env")
file(GLOB _profiles "${PRIVFLOCK_SOURCE_DIR}/deploy/fastdds/*.xml")
file(INSTALL DESTINATION "${PRIVFLOCK_CONFDIR}/fastdds" TYPE FILE
     PERMISSIONS OWNER_READ OWNER_WRITE GROUP_READ WORLD_READ
     FILES ${_profiles})
