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
option(SDDT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SDDT_WERROR "Treat warnings in sddt's own code as errors" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(SddtDependencies)

set(SDDT_WARNINGS -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor)
if(SDDT_WERROR)
  list(APPEND SDDT_WARNINGS -Werror)
endif()
if(SDDT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# One library: the core model (src/), geometry (geometry/, the only place CGAL is included) and
# the solver backends (solvers/, one folder each).
file(GLOB SDDT_CORE_SOURCES CONFIGURE_DEPENDS src/*.cpp)
file(GLOB SDDT_GEOMETRY_SOURCES CONFIGURE_DEPENDS geometry/*.cpp)
file(GLOB_RECURSE SDDT_SOLVER_SOURCES CONFIGURE_DEPENDS solvers/*.cpp)
add_library(sddt SHARED ${SDDT_CORE_SOURCES} ${SDDT_GEOMETRY_SOURCES} ${SDDT_SOLVER_SOURCES})
add_library(sddt::sddt ALIAS sddt)
set_target_properties(sddt PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_include_directories(sddt
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src ${CMAKE_CURRENT_SOURCE_DIR}/geometry
          ${CMAKE_CURRENT_SOURCE_DIR}/solvers)
target_compile_options(sddt PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt
  PUBLIC Eigen3::Eigen
  PRIVATE CGAL::CGAL Boost::boost NLopt::nlopt PkgConfig::IPOPT nlohmann_json::nlohmann_json
          ${OpenCV_LIBS})
target_include_directories(sddt SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# The command-line program.
file(GLOB SDDT_CLI_SOURCES CONFIGURE_DEPENDS src/cli/*.cpp)
add_executable(sddt_cli ${SDDT_CLI_SOURCES})
set_target_properties(sddt_cli PROPERTIES OUTPUT_NAME sddt)
target_include_directories(sddt_cli PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_options(sddt_cli PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_cli PRIVATE sddt CLI11::CLI11 nlohmann_json::nlohmann_json)

if(SDDT_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SDDT_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(SDDT_FUZZ)  # libFuzzer targets, clang only: tests/fuzz/README.md
  add_subdirectory(tests/fuzz)
endif()

# Install rules and an exported package: find_package(sddt) then link sddt::sddt.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
install(TARGETS sddt EXPORT sddtTargets
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(TARGETS sddt_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/sddt DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT sddtTargets NAMESPACE sddt:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sddt)
configure_package_config_file(cmake/sddtConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/sddtConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sddt)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sddtConfigVersion.cmake
                                 COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sddtConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/sddtConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/sddt)
