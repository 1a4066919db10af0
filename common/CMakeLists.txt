# privflock_build_info: which build a binary is (version, git commit, arch,
# compiler), for --version and the workers' status (common/build_info.hpp).
# The commit header is regenerated at every build by cmake/GitCommit.cmake,
# which rewrites it only when the commit or the tree's dirtiness changed, so
# an unchanged tree recompiles nothing and a new commit only build_info.cpp.
set(_build_gen_dir "${CMAKE_CURRENT_BINARY_DIR}/generated")
find_program(GIT_EXECUTABLE git)
add_custom_target(privflock_git_commit
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DOUT=${_build_gen_dir}/privflock_build/git_commit.hpp
          -DGIT=${GIT_EXECUTABLE} -P ${PROJECT_SOURCE_DIR}/cmake/GitCommit.cmake
  BYPRODUCTS ${_build_gen_dir}/privflock_build/git_commit.hpp
  COMMENT "git commit of the source tree"
  VERBATIM)
add_library(privflock_build_info STATIC build_info.cpp)
add_dependencies(privflock_build_info privflock_git_commit)
target_include_directories(privflock_build_info PUBLIC "${PROJECT_SOURCE_DIR}" PRIVATE "${_build_gen_dir}")
target_compile_definitions(privflock_build_info PRIVATE
  PRIVFLOCK_VERSION="${PROJECT_VERSION}"
  PRIVFLOCK_ARCH_BUILT="${privflock_arch}"
  PRIVFLOCK_ARCH_OPTION="${PRIVFLOCK_ARCH}"
  PRIVFLOCK_BUILD_TYPE="${CMAKE_BUILD_TYPE}")

# privflock_common: experiment config, chromosome, flight spec/result, objective,
# repeatable RNG and CPU-independent sin/log, conversions to and from the DDS types. Used by every process.
add_library(privflock_common STATIC
  config.cpp
  json_codec.cpp
  chromosome.cpp
  det_math.cpp
  objective.cpp
  wire.cpp
  atomic_file.cpp
  dds.cpp
  dds_security.cpp
  task_filter.cpp
)
target_include_directories(privflock_common PUBLIC "${PROJECT_SOURCE_DIR}")
# OpenSSL (libssl-dev): the security files are checked before Fast DDS sees them (common/dds_security.hpp).
find_package(OpenSSL REQUIRED)
target_link_libraries(privflock_common PUBLIC privflock_build_info privflock_idl fastrtps nlohmann_json::nlohmann_json spdlog::spdlog)
target_link_libraries(privflock_common PRIVATE OpenSSL::Crypto)

# privflock_gettid_cache: syscall(SYS_gettid) from a per-thread cache (why in
# gettid_cache.cpp). Its object goes into every executable that links
# privflock_common, so that the executable exports `syscall` to libfastrtps.
add_library(privflock_gettid_cache OBJECT gettid_cache.cpp)
target_link_libraries(privflock_gettid_cache PUBLIC ${CMAKE_DL_LIBS})
target_link_libraries(privflock_common INTERFACE $<TARGET_OBJECTS:privflock_gettid_cache> ${CMAKE_DL_LIBS})
# Reached through an INTERFACE link, the object is not built before its
# consumers link by itself (a changed gettid_cache.cpp was linked stale).
add_dependencies(privflock_common privflock_gettid_cache)
