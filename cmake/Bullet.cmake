# Bullet, double precision (Debian ships BulletConfig-float64.cmake beside the
# single-precision config). Double precision keeps long flights well-conditioned
# and makes results independent of float rounding modes. Debian's config file
# gives paths relative to BULLET_ROOT_DIR and no imported target, so wrap it.
find_package(Bullet REQUIRED CONFIG CONFIGS BulletConfig-float64.cmake)
if(NOT TARGET Bullet::Bullet)
  add_library(Bullet::Bullet INTERFACE IMPORTED)
  set(_bullet_libs "")
  foreach(_lib IN ITEMS BulletDynamics-float64 BulletCollision-float64 LinearMath-float64)
    find_library(_bullet_${_lib} NAMES ${_lib} PATHS "${BULLET_ROOT_DIR}/${BULLET_LIBRARY_DIRS}" REQUIRED NO_DEFAULT_PATH)
    list(APPEND _bullet_libs "${_bullet_${_lib}}")
  endforeach()
  set_target_properties(Bullet::Bullet PROPERTIES
    INTERFACE_INCLUDE_DIRECTORIES "${BULLET_ROOT_DIR}/${BULLET_INCLUDE_DIR}"
    INTERFACE_COMPILE_DEFINITIONS "BT_USE_DOUBLE_PRECISION"
    INTERFACE_LINK_LIBRARIES "${_bullet_libs}")
endif()
