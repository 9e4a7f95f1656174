# Finds MuJoCo for mapg's MuJoCo tasks: sets mujoco_FOUND and provides mujoco::mujoco.
# Included by examples/, tests/ and bench/ (an imported target is visible only in the directory that finds it).
#
# Debian's libmujoco-dev 2.2.2 exports an include directory of libqhull-dev (/usr/include/libqhull_r/) that
# MuJoCo's public headers never use; when that package is absent, CMake refuses the target. Drop the
# include directories that do not exist, so the target works with libmujoco-dev alone.
find_package(mujoco CONFIG QUIET)
if(mujoco_FOUND AND TARGET mujoco::mujoco)
  get_target_property(_mapg_mujoco_includes mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
  if(_mapg_mujoco_includes)
    set(_mapg_mujoco_kept "")
    foreach(_dir IN LISTS _mapg_mujoco_includes)
      if(EXISTS "${_dir}" OR _dir MATCHES "^\\$<")
        list(APPEND _mapg_mujoco_kept "${_dir}")
      endif()
    endforeach()
    set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_mapg_mujoco_kept}")
  endif()
endif()
