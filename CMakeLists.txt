cmake_minimum_required(VERSION 3.20)
project(latnav VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(LATNAV_WERROR "Treat warnings as errors" OFF)
option(LATNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(LATNAV_TSAN "Build with ThreadSanitizer (scripts/tsan.sh: learn_tests' on-line trainer)" OFF)
option(LATNAV_FUZZ "Build the libFuzzer harnesses of fuzz/ (clang only; scripts/fuzz.sh, docs/fuzzing.md)" OFF)
option(LATNAV_BUILD_TESTS "Build the unit tests" ON)
option(LATNAV_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(BUILD_SHARED_LIBS "Build shared libraries" ON)

find_program(LATNAV_CCACHE ccache)
if(LATNAV_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${LATNAV_CCACHE})
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
# An installed latnav finds its own libraries (no LD_LIBRARY_PATH): $ORIGIN/../lib.
if(NOT DEFINED CMAKE_INSTALL_RPATH)
  set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
endif()

# One interface target carries the warning flags for every module.
add_library(latnav_warnings INTERFACE)
# -Wno-restrict: GCC 12 false positive on std::string concatenation (GCC bug 105329); clang has no
# such warning (and warns about the unknown option).
target_compile_options(latnav_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict>
  $<$<BOOL:${LATNAV_WERROR}>:-Werror>)
if(LATNAV_SANITIZE)
  target_compile_options(latnav_warnings INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(latnav_warnings INTERFACE -fsanitize=address,undefined)
endif()
if(LATNAV_TSAN)
  if(LATNAV_SANITIZE)
    message(FATAL_ERROR "LATNAV_TSAN and LATNAV_SANITIZE cannot be combined (ThreadSanitizer excludes AddressSanitizer)")
  endif()
  target_compile_options(latnav_warnings INTERFACE -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(latnav_warnings INTERFACE -fsanitize=thread)
endif()
if(LATNAV_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "LATNAV_FUZZ needs clang (libFuzzer): configure with CC=clang CXX=clang++ (scripts/fuzz.sh does)")
  endif()
  if(LATNAV_SANITIZE OR LATNAV_TSAN)
    message(FATAL_ERROR "LATNAV_FUZZ brings its own sanitizers: leave LATNAV_SANITIZE and LATNAV_TSAN off")
  endif()
  # The libraries get libFuzzer's coverage instrumentation without its main (fuzz/ links that).
  target_compile_options(latnav_warnings INTERFACE -fsanitize=fuzzer-no-link,address,undefined
    -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(latnav_warnings INTERFACE -fsanitize=address,undefined)
endif()
install(TARGETS latnav_warnings EXPORT latnavTargets)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(ompl REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs calib3d)
find_package(CLI11 REQUIRED)
# URDF (urdfdom) and exact collision checks (FCL) stay inside latnav_primitives' sources.
find_package(urdfdom REQUIRED)
# tinyxml2 (urdfdom's XML reader): latnav reads the URDF's numbers as written, with their lines.
find_package(tinyxml2 REQUIRED)
find_package(fcl 0.6 REQUIRED)
find_package(Threads REQUIRED)
# GPS (latitude, longitude) to UTM metres (core/src/Gps.cpp; headers kept private). Debian's
# libgeographiclib-dev ships a find module (no CMake config) that sets GeographicLib_LIBRARIES and
# GeographicLib_INCLUDE_DIRS; an upstream install's config gives the target itself.
list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
find_package(GeographicLib REQUIRED)
if(NOT TARGET GeographicLib::GeographicLib)
  add_library(GeographicLib::GeographicLib UNKNOWN IMPORTED)
  set_target_properties(GeographicLib::GeographicLib PROPERTIES IMPORTED_LOCATION "${GeographicLib_LIBRARIES}")
  if(NOT GeographicLib_INCLUDE_DIRS STREQUAL "/usr/include")
    set_target_properties(GeographicLib::GeographicLib PROPERTIES
      INTERFACE_INCLUDE_DIRECTORIES "${GeographicLib_INCLUDE_DIRS}")
  endif()
endif()

configure_file(cmake/Version.hpp.in ${CMAKE_BINARY_DIR}/generated/latnav/core/Version.hpp @ONLY)

# latnav_module(<name> [FOLDER <folder>] SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...
#               [EXCLUDE_HEADERS <file> ...])
# The module's headers are <folder>/include (folder: the name unless given); EXCLUDE_HEADERS are
# left out of its install (another module in the same folder installs them).
function(latnav_module name)
  cmake_parse_arguments(ARG "" "FOLDER" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS;EXCLUDE_HEADERS" ${ARGN})
  if(NOT ARG_FOLDER)
    set(ARG_FOLDER ${name})
  endif()
  add_library(latnav_${name} ${ARG_SOURCES})
  add_library(latnav::${name} ALIAS latnav_${name})
  set_target_properties(latnav_${name} PROPERTIES EXPORT_NAME ${name} OUTPUT_NAME latnav_${name}
    POSITION_INDEPENDENT_CODE ON)
  target_include_directories(latnav_${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/${ARG_FOLDER}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(latnav_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE latnav_warnings ${ARG_PRIVATE_DEPS})
  install(TARGETS latnav_${name} EXPORT latnavTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  set(_exclude "")
  foreach(_h ${ARG_EXCLUDE_HEADERS})
    list(APPEND _exclude PATTERN ${_h} EXCLUDE)
  endforeach()
  if(ARG_FOLDER STREQUAL name)
    install(DIRECTORY ${ARG_FOLDER}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} ${_exclude})
  endif()
endfunction()

include(cmake/Sources.cmake)
# The ROS 1 bag reader (latnav::rosbag, sources and headers in io/), optional: LATNAV_WITH_ROSBAG.
include(io/CMakeLists.txt)

target_include_directories(latnav_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_BINARY_DIR}/generated>)
install(FILES ${CMAKE_BINARY_DIR}/generated/latnav/core/Version.hpp
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/latnav/core)

# The command-line tool.
add_executable(latnav ${LATNAV_APP_SOURCES})
target_compile_definitions(latnav PRIVATE LATNAV_SOURCE_ROOT="${PROJECT_SOURCE_DIR}"
  LATNAV_SHARE_ROOT="${CMAKE_INSTALL_FULL_DATADIR}/latnav")
target_include_directories(latnav PRIVATE ${PROJECT_SOURCE_DIR}/app)
target_link_libraries(latnav PRIVATE latnav::experiments CLI11::CLI11 nlohmann_json::nlohmann_json
  opencv_core opencv_imgcodecs opencv_imgproc latnav_warnings)
if(TARGET latnav_rosbag)
  target_link_libraries(latnav PRIVATE latnav::rosbag)
  target_compile_definitions(latnav PRIVATE LATNAV_WITH_ROSBAG=1)
endif()
install(TARGETS latnav RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY profiles/ DESTINATION ${CMAKE_INSTALL_DATADIR}/latnav/profiles OPTIONAL)
install(DIRECTORY features/ DESTINATION ${CMAKE_INSTALL_DATADIR}/latnav/features)
install(FILES sim/demonstrator.yaml DESTINATION ${CMAKE_INSTALL_DATADIR}/latnav/sim)

install(EXPORT latnavTargets NAMESPACE latnav:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/latnav)
configure_package_config_file(cmake/latnavConfig.cmake.in
  ${CMAKE_BINARY_DIR}/latnavConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/latnav)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/latnavConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/latnavConfig.cmake ${CMAKE_BINARY_DIR}/latnavConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/latnav)

if(LATNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(LATNAV_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(LATNAV_FUZZ)
  add_subdirectory(fuzz)
endif()

# Python bindings (python/, docs/python.md), for Debian's interpreter by default: apt installs
# python3-numpy and python3-pytest for /usr/bin/python3, not for a python3 earlier on PATH.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "The Python the bindings are built for")
endif()
set(PYBIND11_FINDPYTHON ON)
find_package(Python 3.8 QUIET COMPONENTS Interpreter Development.Module)
if(Python_FOUND)
  find_package(pybind11 CONFIG QUIET)
endif()
set(_latnav_python_default OFF)
if(NOT pybind11_FOUND)
  message(STATUS "latnav: Python bindings off (pybind11 or the Python headers not found: apt-get install pybind11-dev)")
elseif(LATNAV_SANITIZE OR LATNAV_TSAN OR LATNAV_FUZZ)
  message(STATUS "latnav: Python bindings off under the sanitizers (the interpreter would need their runtimes preloaded)")
else()
  set(_latnav_python_default ON)
endif()
option(LATNAV_BUILD_PYTHON "Build the Python bindings (needs pybind11)" ${_latnav_python_default})
if(LATNAV_BUILD_PYTHON)
  if(NOT pybind11_FOUND)
    message(FATAL_ERROR "LATNAV_BUILD_PYTHON is ON but pybind11 (or Python ${Python_EXECUTABLE}'s headers) was not found")
  endif()
  add_subdirectory(python)
endif()
