# latnav's Python bindings (docs/python.md): the extension `latnav._latnav` (pybind11) and the
# `latnav` package around it. Built into <build>/python/latnav/ so that PYTHONPATH=<build>/python
# imports it from the build tree; installed into LATNAV_PYTHON_INSTALL_DIR (under the prefix).
# The top-level CMakeLists.txt finds Python (Debian's /usr/bin/python3 by default) and pybind11.

# Default: a folder on the interpreter's sys.path under the prefix: Debian's own for /usr, Debian's
# local one (/usr/local/lib/python3.X/dist-packages) for other prefixes, else CPython's site-packages.
if(CMAKE_INSTALL_PREFIX STREQUAL "/usr")
  set(_latnav_python_default_dir "lib/python3/dist-packages")
elseif(EXISTS /usr/lib/python3/dist-packages)
  set(_latnav_python_default_dir "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/dist-packages")
else()
  set(_latnav_python_default_dir "lib/python${Python_VERSION_MAJOR}.${Python_VERSION_MINOR}/site-packages")
endif()
set(LATNAV_PYTHON_INSTALL_DIR "${_latnav_python_default_dir}" CACHE STRING
  "Where the install puts the latnav package, relative to the prefix (or absolute)")
set(LATNAV_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/latnav)

# NO_EXTRAS: no link-time optimisation or stripping (the bindings are thin; LTO would only slow
# the link and bring its own warnings under -Werror).
pybind11_add_module(latnav_python MODULE NO_EXTRAS
  src/Module.cpp
  src/CoreBindings.cpp
  src/CostlayerBindings.cpp
  src/LearnBindings.cpp
  src/NavstackBindings.cpp
  src/SimBindings.cpp)
set_target_properties(latnav_python PROPERTIES
  OUTPUT_NAME _latnav
  LIBRARY_OUTPUT_DIRECTORY ${LATNAV_PYTHON_PACKAGE_DIR})
# Installed, the extension finds the latnav libraries relative to its own folder, wherever the
# prefix is (the build tree's RPATH is CMake's own).
if(IS_ABSOLUTE "${LATNAV_PYTHON_INSTALL_DIR}")
  set(_latnav_python_dir "${LATNAV_PYTHON_INSTALL_DIR}/latnav")
else()
  set(_latnav_python_dir "${CMAKE_INSTALL_PREFIX}/${LATNAV_PYTHON_INSTALL_DIR}/latnav")
endif()
file(RELATIVE_PATH _latnav_python_rpath "${_latnav_python_dir}" "${CMAKE_INSTALL_FULL_LIBDIR}")
set_target_properties(latnav_python PROPERTIES INSTALL_RPATH "$ORIGIN/${_latnav_python_rpath}")
# As DT_RPATH, not RUNPATH: the installed latnav libraries carry no search path of their own, and
# only an RPATH is searched for their dependencies too (e.g. lattice's on primitives) when the
# prefix is not in the loader's default paths.
target_link_options(latnav_python PRIVATE "LINKER:--disable-new-dtags")
target_compile_definitions(latnav_python PRIVATE LATNAV_SOURCE_ROOT="${PROJECT_SOURCE_DIR}"
  LATNAV_SHARE_ROOT="${CMAKE_INSTALL_FULL_DATADIR}/latnav")
target_link_libraries(latnav_python PRIVATE latnav::core latnav::io latnav::costlayers latnav::perception latnav::learn latnav::baselines
  latnav::navstack latnav::sim latnav::experiments latnav_warnings)

# The pure-Python part of the package beside the extension, copied again whenever it changes.
add_custom_command(OUTPUT ${LATNAV_PYTHON_PACKAGE_DIR}/__init__.py
  COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/latnav/__init__.py ${LATNAV_PYTHON_PACKAGE_DIR}/__init__.py
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/latnav/__init__.py
  COMMENT "latnav Python package in ${LATNAV_PYTHON_PACKAGE_DIR}")
add_custom_target(latnav_python_package ALL DEPENDS ${LATNAV_PYTHON_PACKAGE_DIR}/__init__.py)
add_dependencies(latnav_python latnav_python_package)

install(TARGETS latnav_python LIBRARY DESTINATION ${LATNAV_PYTHON_INSTALL_DIR}/latnav)
install(FILES latnav/__init__.py DESTINATION ${LATNAV_PYTHON_INSTALL_DIR}/latnav)

# Under the sanitizers the interpreter would need their runtimes preloaded: no Python tests there.
if(LATNAV_BUILD_TESTS AND NOT LATNAV_SANITIZE AND NOT LATNAV_TSAN)
  # tests/python with Debian's pytest, against the module in the build tree and the CLI beside it.
  # LATNAV_DATA (../shared/data) is read from the environment ctest runs in; tests that need it
  # skip, saying so, without it.
  add_test(NAME python_bindings
    COMMAND ${Python_EXECUTABLE} -m pytest -v -p no:cacheprovider ${PROJECT_SOURCE_DIR}/tests/python)
  set_tests_properties(python_bindings PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;LATNAV_BIN=$<TARGET_FILE:latnav>;LATNAV_SOURCE_DIR=${PROJECT_SOURCE_DIR};LATNAV_BUILD_DIR=${CMAKE_BINARY_DIR};CMAKE_COMMAND=${CMAKE_COMMAND};LATNAV_PYTHON_INSTALL_DIR=${LATNAV_PYTHON_INSTALL_DIR}"
    TIMEOUT 900)
  # The example end to end (world, demonstrations, training, plan, picture): it must keep running.
  add_test(NAME python_example_train_and_plan
    COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/train_and_plan.py
            ${CMAKE_CURRENT_BINARY_DIR}/train_and_plan.png)
  set_tests_properties(python_example_train_and_plan PROPERTIES
    ENVIRONMENT "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg" TIMEOUT 600)
endif()
