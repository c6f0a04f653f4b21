# The thin `sddt` program: one file per subcommand, parsing with CLI11, work done by the libraries.
# command.cpp (registry, dispatch, exit codes, file and number checks), numbers.cpp (number
# parsing, also compiled alone by the fuzz target) and helper_programs.cpp (the subcommands run by
# helper programs) are shared with the helpers: `sddt-viz` (viz/), `sddt-robot` (robot/) and the
# bench harness's `sddt-bench`. `sddt` links neither viz nor robot, so fit, validate and eval do
# not load Qt, KDL or ROS's console at start-up.
add_library(sddt_cli_framework STATIC command.cpp numbers.cpp helper_programs.cpp)
target_include_directories(sddt_cli_framework PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(sddt_cli_framework PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_cli_framework PUBLIC CLI11::CLI11 sddt_core PRIVATE ${CMAKE_DL_LIBS})

file(GLOB SDDT_CLI_SOURCES CONFIGURE_DEPENDS *.cpp)
list(REMOVE_ITEM SDDT_CLI_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/command.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/numbers.cpp ${CMAKE_CURRENT_SOURCE_DIR}/helper_programs.cpp)
add_executable(sddt_cli ${SDDT_CLI_SOURCES})
set_target_properties(sddt_cli PROPERTIES OUTPUT_NAME sddt RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(sddt_cli PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_cli PRIVATE sddt_cli_framework sddt_fit sddt_geometry sddt_core
                      nlohmann_json::nlohmann_json)

# The arm options and the execution file, shared by `sddt-robot` and the robot figures of `sddt-viz`.
add_library(sddt_cli_robot_input STATIC robot/robot_input.cpp)
target_include_directories(sddt_cli_robot_input PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/robot)
target_compile_options(sddt_cli_robot_input PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_cli_robot_input PUBLIC sddt_cli_framework sddt_robot
                      PRIVATE nlohmann_json::nlohmann_json)

add_executable(sddt_viz_cli viz/main.cpp viz/gallery.cpp viz/overlay.cpp viz/plot.cpp viz/sketch.cpp)
set_target_properties(sddt_viz_cli PROPERTIES OUTPUT_NAME sddt-viz
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(sddt_viz_cli PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_viz_cli PRIVATE sddt_cli_robot_input sddt_cli_framework sddt_viz
                      sddt_robot sddt_fit sddt_geometry sddt_core nlohmann_json::nlohmann_json)
if(SDDT_WITH_GUI)
  target_compile_definitions(sddt_viz_cli PRIVATE SDDT_WITH_GUI=1)
endif()

add_executable(sddt_robot_cli robot/main.cpp robot/execute.cpp)
set_target_properties(sddt_robot_cli PROPERTIES OUTPUT_NAME sddt-robot
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(sddt_robot_cli PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_robot_cli PRIVATE sddt_cli_robot_input sddt_cli_framework sddt_robot
                      sddt_geometry sddt_core nlohmann_json::nlohmann_json)
# `sddt` runs them: building it builds them.
add_dependencies(sddt_cli sddt_viz_cli sddt_robot_cli)
