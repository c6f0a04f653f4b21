# Finds every dependency with CMake's own find_package / pkg-config and, when one is missing,
# names the Debian package that provides it (scripts/install-deps.sh installs them all).
include_guard(GLOBAL)
find_package(PkgConfig QUIET)

function(sddt_missing what debian_package)
  message(FATAL_ERROR
    "sddt: ${what} was not found. Install the Debian package '${debian_package}' "
    "(or run scripts/install-deps.sh, which installs every dependency).")
endfunction()

macro(sddt_find_config name debian_package)
  find_package(${name} ${ARGN} QUIET)
  if(NOT ${name}_FOUND)
    sddt_missing("${name}" "${debian_package}")
  endif()
endmacro()

sddt_find_config(Eigen3 libeigen3-dev 3.3 NO_MODULE)
sddt_find_config(Boost libboost-dev 1.70)
set(CGAL_DO_NOT_WARN_ABOUT_CMAKE_BUILD_TYPE TRUE)
sddt_find_config(CGAL libcgal-dev)
if(SDDT_WITH_NLOPT)
  sddt_find_config(NLopt libnlopt-dev)
endif()
sddt_find_config(nlohmann_json nlohmann-json3-dev 3.2)
sddt_find_config(CLI11 libcli11-dev)
# geometry: core imgproc calib3d, and imgcodecs videoio to read and write images (only in its
# codecs module, libsddt_codecs.so, loaded on first use); viz: highgui only for the interactive
# sketch window (SDDT_WITH_GUI).
set(SDDT_OPENCV_COMPONENTS core imgproc imgcodecs videoio calib3d)
if(SDDT_WITH_GUI)
  list(APPEND SDDT_OPENCV_COMPONENTS highgui)
endif()
sddt_find_config(OpenCV libopencv-dev COMPONENTS ${SDDT_OPENCV_COMPONENTS})
if(SDDT_WITH_IPOPT)
  if(NOT PkgConfig_FOUND)
    sddt_missing("pkg-config" "pkg-config")
  endif()
  pkg_check_modules(IPOPT QUIET IMPORTED_TARGET ipopt)
  if(NOT IPOPT_FOUND)
    sddt_missing("Ipopt (pkg-config module 'ipopt')" "coinor-libipopt-dev")
  endif()
endif()

# robot: KDL (orocos-kdl), kdl_parser and urdfdom, found by their headers and libraries (Debian's
# kdl_parser CMake config would pull in ROS's rosconsole and urdf packages as well).
macro(sddt_find_header_library prefix header library debian_package)
  find_path(${prefix}_INCLUDE_DIR ${header})
  find_library(${prefix}_LIBRARY ${library})
  if(NOT ${prefix}_INCLUDE_DIR OR NOT ${prefix}_LIBRARY)
    sddt_missing("${header} / lib${library}" "${debian_package}")
  endif()
endmacro()
sddt_find_header_library(SDDT_KDL kdl/chain.hpp orocos-kdl liborocos-kdl-dev)
sddt_find_header_library(SDDT_KDL_PARSER kdl_parser/kdl_parser.hpp kdl_parser libkdl-parser-dev)
sddt_find_header_library(SDDT_URDFDOM urdf_parser/urdf_parser.h urdfdom_model liburdfdom-dev)
sddt_find_header_library(SDDT_CONSOLE_BRIDGE console_bridge/console.h console_bridge
                         libconsole-bridge-dev)
