# DDS types: every .idl listed here is compiled by fastddsgen (with type
# objects, so content filters and generic DDS tools can use them) into the
# build tree and linked into privflock_idl; cmake/OnceTypeRegistration.cmake
# then makes its per-constructor type registration run once per process.
# Add a type: add its file below.
set(PRIVFLOCK_IDL_FILES
  flight.idl
  status.idl
)

find_program(FASTDDSGEN fastddsgen REQUIRED)
set(_gen_dir "${CMAKE_CURRENT_BINARY_DIR}/generated/privflock_idl")
set(_gen_sources "")
foreach(_idl IN LISTS PRIVFLOCK_IDL_FILES)
  get_filename_component(_stem "${_idl}" NAME_WE)
  set(_outs
    "${_gen_dir}/${_stem}.h" "${_gen_dir}/${_stem}.cxx"
    "${_gen_dir}/${_stem}PubSubTypes.h" "${_gen_dir}/${_stem}PubSubTypes.cxx"
    "${_gen_dir}/${_stem}TypeObject.h" "${_gen_dir}/${_stem}TypeObject.cxx")
  add_custom_command(
    OUTPUT ${_outs}
    COMMAND ${CMAKE_COMMAND} -E make_directory "${_gen_dir}"
    COMMAND ${FASTDDSGEN} -typeobject -replace -d "${_gen_dir}" "${CMAKE_CURRENT_SOURCE_DIR}/${_idl}"
    COMMAND ${CMAKE_COMMAND} "-DTYPE_OBJECT_FILE=${_gen_dir}/${_stem}TypeObject.cxx" "-DSTEM=${_stem}"
            -P "${PROJECT_SOURCE_DIR}/cmake/OnceTypeRegistration.cmake"
    DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/${_idl}" "${PROJECT_SOURCE_DIR}/cmake/OnceTypeRegistration.cmake"
    COMMENT "fastddsgen ${_idl}"
    VERBATIM)
  list(APPEND _gen_sources ${_outs})
endforeach()

add_library(privflock_idl STATIC ${_gen_sources})
# Generated code is not ours to warn about.
target_compile_options(privflock_idl PRIVATE -w)
target_include_directories(privflock_idl PUBLIC "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_link_libraries(privflock_idl PUBLIC fastrtps fastcdr)
set_target_properties(privflock_idl PROPERTIES POSITION_INDEPENDENT_CODE ON)
