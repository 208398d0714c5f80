# Included into every CMake project of the workspace through CMAKE_PROJECT_INCLUDE
# (see scripts/setup.sh). The ROS 2 Jazzy wheels on PyPI export CMake targets whose
# INTERFACE_INCLUDE_DIRECTORIES still name the machine they were built on
# (/opt/python/...). CMake refuses to generate with a non-existent include path, so
# at the end of configuration we drop those entries from every imported target.
# On a system ROS 2 install no target carries such paths and this does nothing.

function(_pushlearn_drop_stale_includes)
  get_property(_targets DIRECTORY "${CMAKE_SOURCE_DIR}" PROPERTY IMPORTED_TARGETS)
  foreach(_target IN LISTS _targets)
    get_target_property(_dirs ${_target} INTERFACE_INCLUDE_DIRECTORIES)
    if(NOT _dirs)
      continue()
    endif()
    set(_kept "")
    foreach(_dir IN LISTS _dirs)
      if(NOT _dir MATCHES "^/opt/python/")
        list(APPEND _kept "${_dir}")
      endif()
    endforeach()
    set_target_properties(${_target} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_kept}")
  endforeach()
endfunction()

cmake_language(DEFER DIRECTORY "${CMAKE_SOURCE_DIR}" CALL _pushlearn_drop_stale_includes)
