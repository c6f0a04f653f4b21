# sddt_add_library(NAME room SOURCES ...): one shared library per room, exported as sddt::<room>,
# with its public headers in include/<room>/ (and only those: the rooms it links add theirs).
include_guard(GLOBAL)

function(sddt_add_library room)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  set(target sddt_${room})
  add_library(${target} SHARED ${ARG_SOURCES})
  add_library(sddt::${room} ALIAS ${target})
  set_target_properties(${target} PROPERTIES
    EXPORT_NAME ${room} VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
  target_include_directories(${target} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include/${room}> $<INSTALL_INTERFACE:include>)
  target_compile_options(${target} PRIVATE ${SDDT_WARNINGS})
endfunction()

# sddt_add_component(NAME SOURCES ...): a static, position-independent piece of a room (a solver
# backend) linked privately into that room's shared library.
function(sddt_add_component name)
  cmake_parse_arguments(ARG "" "" "SOURCES" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_compile_options(${name} PRIVATE ${SDDT_WARNINGS})
endfunction()
