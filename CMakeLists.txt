cmake_minimum_required(VERSION 3.20)
project(sddt VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Orbitally stable dynamical systems from one closed sketch")

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SDDT_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SDDT_BUILD_BENCHMARKS "Build the Google Benchmark kernels" ON)
option(SDDT_WITH_IPOPT "Build the Ipopt epigraph backend (sddt::fit_ipopt)" ON)
option(SDDT_WITH_NLOPT "Build the NLopt backends: the epigraph methods and the smooth surrogate" ON)
option(SDDT_WITH_GUI "Build the interactive sketch window (OpenCV highgui)" ON)
option(SDDT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SDDT_WERROR "Treat warnings in sddt's own code as errors" OFF)
option(SDDT_WITH_PYTHON "Build the Python package sddt (pybind11) and its pytest suite" ON)
set(SDDT_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
    "The interpreter the Python package is built and tested for (Debian's, with its numpy)")

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SddtDependencies)
include(SddtTargets)

set(SDDT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(SDDT_WERROR)
  list(APPEND SDDT_WARNINGS -Werror)
endif()
if(SDDT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
# Record only the libraries a target uses, as Debian's GCC does by default, except with -fsanitize
# (it then links every library named, e.g. OpenCV's codecs through highgui's CMake interface). So
# the sanitizer build loads what the release build loads: the codecs only through their module
# (geometry/internal/codecs.hpp). The sanitizer runtimes keep their own --no-as-needed.
add_link_options(LINKER:--as-needed)

# One build target per room; each sees only the public headers of the targets it links, so a
# layering violation fails to build (README.md, "Architecture"):
#   sddt::core      src/core/    include/core/sddt/      Eigen, Boost.Odeint, nlohmann-json
#   sddt::geometry  geometry/    include/geometry/sddt/  core + CGAL, OpenCV (codecs: a module)
#   sddt::fit       solvers/     include/fit/sddt/       geometry + one static target per backend
#   sddt::viz       src/viz/     include/viz/sddt/       fit + OpenCV imgproc (highgui: GUI)
#   sddt::robot     src/robot/   include/robot/sddt/     core + KDL, kdl_parser, urdfdom (private)
#   sddt            src/cli/     the command-line program (core, geometry, fit)
#   sddt-viz        src/cli/viz/  its figures and sketch window (`sddt plot` etc. run it)
#   sddt-robot      src/cli/robot/  its arm execution (`sddt execute` runs it)
#   sddt-bench      bench/harness/  the experiment harness behind `sddt bench`
#   sddt._sddt      src/python/  the Python package `sddt` (pybind11), SDDT_WITH_PYTHON
include(GNUInstallDirs)  # before the rooms: geometry records where its codecs module installs
# Installed, the programs and libraries find sddt's own libraries relative to themselves (bin/ ->
# ../lib, lib/ -> itself): no LD_LIBRARY_PATH, and the prefix can move. Set before the rooms, whose
# targets take it when they are made; the Python module sets its own.
file(RELATIVE_PATH sddt_libdir_from_bindir ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
set(CMAKE_INSTALL_RPATH "$ORIGIN/${sddt_libdir_from_bindir}" "$ORIGIN")
add_subdirectory(src/core)
add_subdirectory(geometry)
add_subdirectory(solvers)
add_subdirectory(src/viz)
add_subdirectory(src/robot)
add_subdirectory(src/cli)

# The umbrella target for existing consumers: every library.
add_library(sddt INTERFACE)
add_library(sddt::sddt ALIAS sddt)
target_link_libraries(sddt INTERFACE sddt_core sddt_geometry sddt_fit sddt_viz sddt_robot)

add_subdirectory(bench)  # the harness always (`sddt bench` runs it); the kernels when enabled
if(SDDT_WITH_PYTHON)
  add_subdirectory(src/python)  # after bench: the module runs the harness (bench/dask_bench.py)
endif()
if(SDDT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SDDT_FUZZ)  # libFuzzer targets, clang only: tests/fuzz/README.md
  add_subdirectory(tests/fuzz)
endif()

# Install rules and an exported package: find_package(sddt) then link sddt::core (a controller),
# sddt::geometry, sddt::fit, sddt::viz, sddt::robot or the umbrella sddt::sddt. The headers of every room
# install into one include/sddt/.
include(CMakePackageConfigHelpers)
install(TARGETS sddt_core sddt_geometry sddt_fit sddt_viz sddt_robot sddt EXPORT sddtTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS sddt_cli sddt_viz_cli sddt_robot_cli sddt_bench_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS sddt_codecs LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})  # loaded at run time
foreach(room core geometry fit viz robot)
  install(DIRECTORY include/${room}/sddt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endforeach()
install(EXPORT sddtTargets NAMESPACE sddt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sddt)
configure_package_config_file(cmake/sddtConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/sddtConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sddt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sddtConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sddtConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/sddtConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sddt)
