# The thin `sddt` program: one file per subcommand, parsing with CLI11, work done by the libraries.
# command.cpp (registry, dispatch, exit codes, file and number checks) and numbers.cpp (number
# parsing, also compiled alone by the fuzz target) are shared with the bench harness's `sddt-bench`.
add_library(sddt_cli_framework STATIC command.cpp numbers.cpp)
target_include_directories(sddt_cli_framework PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(sddt_cli_framework PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_cli_framework PUBLIC CLI11::CLI11 sddt_core)

file(GLOB SDDT_CLI_SOURCES CONFIGURE_DEPENDS *.cpp)
list(REMOVE_ITEM SDDT_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/command.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/numbers.cpp)
add_executable(sddt_cli ${SDDT_CLI_SOURCES})
set_target_properties(sddt_cli PROPERTIES OUTPUT_NAME sddt RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(sddt_cli PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_cli PRIVATE sddt_cli_framework sddt_viz sddt_robot sddt_fit sddt_geometry sddt_core
                      nlohmann_json::nlohmann_json)
if(SDDT_WITH_GUI)
  target_compile_definitions(sddt_cli PRIVATE SDDT_WITH_GUI=1)
endif()
