# Interoperability with another DDS vendor (issue 16): Eclipse Cyclone DDS 0.10
# from Debian (cyclonedds-dev for the library, cyclonedds-tools for idlc; both
# installed by deploy/install-deps.sh). Required when tests are built: without
# it nothing shows that another vendor can read and write our topics.
#
# cyclone_peer is compiled from idl/*.idl by Cyclone's own idlc, as another
# lab's tool would be; nothing of privflock's code is linked into it.
enable_language(C)
find_package(CycloneDDS CONFIG QUIET)
find_program(CYCLONE_IDLC idlc)
if(NOT CycloneDDS_FOUND OR NOT CYCLONE_IDLC)
  message(FATAL_ERROR "The interoperability tests need Eclipse Cyclone DDS: install the Debian packages "
                      "cyclonedds-dev and cyclonedds-tools (deploy/install-deps.sh does), or configure with "
                      "-DPRIVFLOCK_BUILD_TESTS=OFF")
endif()

set(_cyclone_gen "${CMAKE_CURRENT_BINARY_DIR}/cyclone_idl")
set(_cyclone_sources "")
foreach(_idl flight status)
  set(_outs "${_cyclone_gen}/${_idl}.c" "${_cyclone_gen}/${_idl}.h")
  add_custom_command(
    OUTPUT ${_outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_cyclone_gen}"
    COMMAND ${CYCLONE_IDLC} -o "${_cyclone_gen}" "${PROJECT_SOURCE_DIR}/idl/${_idl}.idl"
    DEPENDS "${PROJECT_SOURCE_DIR}/idl/${_idl}.idl"
    COMMENT "idlc (Cyclone DDS) ${_idl}.idl"
    VERBATIM)
  list(APPEND _cyclone_sources ${_outs})
endforeach()

add_executable(cyclone_peer cyclone_peer.c ${_cyclone_sources})
set_target_properties(cyclone_peer PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_include_directories(cyclone_peer PRIVATE "${_cyclone_gen}")
target_link_libraries(cyclone_peer PRIVATE CycloneDDS::ddsc m)

# Domains 180..189 (see tests/interop/cyclone_interop.sh for which case uses which).
foreach(case bridge_run monitor_sees_cyclone monitor_sees_cyclone_lan)
  add_test(NAME interop_cyclone_${case}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cyclone_interop.sh ${case} $<TARGET_FILE:cyclone_peer>
            $<TARGET_FILE:flock-coordinator> $<TARGET_FILE:flock-worker> $<TARGET_FILE:flock-monitor>
            ${PROJECT_SOURCE_DIR})
  set_tests_properties(interop_cyclone_${case} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

# Content filters (the worker-id filter and the built-in SQL filter) still pass
# exactly their samples with TypeInformation left out of the announcements
# (DDS domain 189).
privflock_add_gtest(test_dds_filters SOURCES test_dds_filters.cpp LIBS privflock_common)
