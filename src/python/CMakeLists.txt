# The Python package `sddt`: the compiled module sddt._sddt (pybind11, Debian's pybind11-dev)
# and the pure-Python files beside it, laid out in the build tree as an importable package
# (PYTHONPATH=build/python) and installed into the interpreter's site-packages.
#
# Built and tested against the system interpreter /usr/bin/python3 (Debian's numpy, pytest,
# matplotlib and distributed are packages of that interpreter): a `python3` found first on PATH
# may be another one without them. Override with -DSDDT_PYTHON_EXECUTABLE=...
include(GNUInstallDirs)
set(Python_EXECUTABLE ${SDDT_PYTHON_EXECUTABLE})
set(PYBIND11_FINDPYTHON ON)
string(CONCAT sddt_python_hint
  "the Python package needs ${SDDT_PYTHON_EXECUTABLE} with its headers and pybind11 (Debian: "
  "python3-dev pybind11-dev python3-numpy; scripts/install-deps.sh installs them); or configure "
  "with -DSDDT_WITH_PYTHON=OFF")
find_package(Python COMPONENTS Interpreter Development.Module)
if(NOT Python_FOUND)
  message(FATAL_ERROR "sddt: ${sddt_python_hint}")
endif()
find_package(pybind11 2.10 CONFIG)
if(NOT pybind11_FOUND)
  message(FATAL_ERROR "sddt: ${sddt_python_hint}")
endif()

# Where the package installs, relative to CMAKE_INSTALL_PREFIX: the interpreter's own scheme
# (Debian: lib/python3.X/dist-packages, on sys.path for the prefix /usr/local).
if(NOT SDDT_PYTHON_INSTALL_DIR)
  execute_process(
    COMMAND ${Python_EXECUTABLE} -c
      "import sysconfig; p = sysconfig.get_path('platlib', sysconfig.get_default_scheme(), vars={'platbase': '@', 'base': '@'}); print(p.replace('@/local/', '', 1).replace('@/', '', 1))"
    OUTPUT_VARIABLE SDDT_PYTHON_INSTALL_DIR OUTPUT_STRIP_TRAILING_WHITESPACE COMMAND_ERROR_IS_FATAL ANY)
endif()
set(SDDT_PYTHON_INSTALL_DIR ${SDDT_PYTHON_INSTALL_DIR} CACHE STRING
    "Install directory of the Python package, relative to the prefix")
# Installed, the module finds the sddt libraries relative to itself: the prefix can move.
file(RELATIVE_PATH libdir_from_package /${SDDT_PYTHON_INSTALL_DIR}/sddt /${CMAKE_INSTALL_LIBDIR})

set(package_dir ${PROJECT_BINARY_DIR}/python/sddt)
# NO_EXTRAS: no link-time optimisation (minutes of linking for nothing measurable here).
pybind11_add_module(sddt_python MODULE NO_EXTRAS
  module.cpp convert.cpp bind_sketch.cpp bind_model.cpp bind_fit.cpp bind_bench.cpp)
set_target_properties(sddt_python PROPERTIES
  OUTPUT_NAME _sddt LIBRARY_OUTPUT_DIRECTORY ${package_dir}
  INSTALL_RPATH "$ORIGIN/${libdir_from_package}")
target_compile_options(sddt_python PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_python PRIVATE sddt_bench_harness sddt_fit sddt_geometry sddt_core
                      nlohmann_json::nlohmann_json)

configure_file(sddt/__init__.py ${package_dir}/__init__.py @ONLY)
configure_file(sddt/__init__.pyi ${package_dir}/__init__.pyi COPYONLY)
configure_file(sddt/py.typed ${package_dir}/py.typed COPYONLY)

install(TARGETS sddt_python LIBRARY DESTINATION ${SDDT_PYTHON_INSTALL_DIR}/sddt)
install(FILES ${package_dir}/__init__.py ${package_dir}/__init__.pyi ${package_dir}/py.typed
        DESTINATION ${SDDT_PYTHON_INSTALL_DIR}/sddt)
