# latnav_rosbag (latnav::rosbag): the ROS 1 bag reader (io/src/RosBag.cpp, latnav/io/RosBag.hpp),
# through Debian's librosbag-storage-dev and the nav_msgs / sensor_msgs / geometry_msgs headers.
# A target of its own beside latnav::io (the file formats, cmake/Sources.cmake): it is optional, and
# it decodes camera images into perception's label images, so it sits above latnav::perception.
# Included (not add_subdirectory) from the top-level CMakeLists.txt, after cmake/Sources.cmake.
#
# Debian's rosbag_storageConfig.cmake is not used: it find_package()s pluginlib, which is the
# ROS 2 (ament) one and runs ament's Python templates with the first python3 on PATH, failing the
# whole configure where that Python lacks ament_package; its pkg-config file needs a pluginlib.pc
# that Debian does not ship. The headers and libraries are found directly instead.

# Each header, then the folder under /usr/include it sits in (- when it is /usr/include itself)
# (Debian's ROS 2 packages, which pluginlib's headers pull in, install one folder deeper).
set(_latnav_ros1_headers
  rosbag/bag.h - nav_msgs/Odometry.h - sensor_msgs/LaserScan.h - sensor_msgs/Joy.h -
  geometry_msgs/Pose.h - pluginlib/class_loader.hpp pluginlib class_loader/class_loader.hpp class_loader
  rcpputils/shared_library.hpp rcpputils rcutils/allocator.h rcutils
  ament_index_cpp/get_package_prefix.hpp ament_index_cpp)
set(LATNAV_ROS1_INCLUDE_DIRS "")
set(LATNAV_ROS1_LIBRARIES "")
set(_latnav_ros1_missing "")
list(LENGTH _latnav_ros1_headers _n)
math(EXPR _last "${_n} - 1")
foreach(_i RANGE 0 ${_last} 2)
  math(EXPR _j "${_i} + 1")
  list(GET _latnav_ros1_headers ${_i} _header)
  list(GET _latnav_ros1_headers ${_j} _suffix)
  string(MAKE_C_IDENTIFIER "${_header}" _var)
  if(_suffix STREQUAL "-")
    find_path(LATNAV_ROS1_${_var} ${_header})
  else()
    find_path(LATNAV_ROS1_${_var} ${_header} PATH_SUFFIXES ${_suffix})
  endif()
  if(LATNAV_ROS1_${_var})
    # The compiler's own folders (/usr/include) must not become -isystem (it breaks #include_next).
    if(NOT LATNAV_ROS1_${_var} IN_LIST CMAKE_CXX_IMPLICIT_INCLUDE_DIRECTORIES)
      list(APPEND LATNAV_ROS1_INCLUDE_DIRS ${LATNAV_ROS1_${_var}})
    endif()
  else()
    list(APPEND _latnav_ros1_missing ${_header})
  endif()
endforeach()
foreach(_lib rosbag_storage rostime roscpp_serialization cpp_common console_bridge boost_filesystem)
  find_library(LATNAV_ROS1_LIB_${_lib} ${_lib})
  if(LATNAV_ROS1_LIB_${_lib})
    list(APPEND LATNAV_ROS1_LIBRARIES ${LATNAV_ROS1_LIB_${_lib}})
  else()
    list(APPEND _latnav_ros1_missing lib${_lib})
  endif()
endforeach()
list(REMOVE_DUPLICATES LATNAV_ROS1_INCLUDE_DIRS)

set(_latnav_rosbag_default OFF)
if(_latnav_ros1_missing)
  list(JOIN _latnav_ros1_missing ", " _missing_text)
  message(STATUS "latnav: ROS bag reading off (not found: ${_missing_text}; apt-get install librosbag-storage-dev "
                 "libnav-msgs-dev libsensor-msgs-dev libgeometry-msgs-dev)")
else()
  set(_latnav_rosbag_default ON)
endif()
option(LATNAV_WITH_ROSBAG "Build latnav::rosbag, the ROS 1 bag reader (Debian's librosbag-storage-dev)" ${_latnav_rosbag_default})
if(LATNAV_WITH_ROSBAG)
  if(_latnav_ros1_missing)
    message(FATAL_ERROR "LATNAV_WITH_ROSBAG is ON but these were not found: ${_missing_text}")
  endif()
  latnav_module(rosbag FOLDER io
    SOURCES io/src/RosBag.cpp
    PUBLIC_DEPS latnav::perception
    PRIVATE_DEPS ${LATNAV_ROS1_LIBRARIES})
  install(FILES io/include/latnav/io/RosBag.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/latnav/io)
  # SYSTEM: the generated ROS headers warn under -Wextra -Wpedantic -Wshadow.
  target_include_directories(latnav_rosbag SYSTEM PRIVATE ${LATNAV_ROS1_INCLUDE_DIRS})
endif()
