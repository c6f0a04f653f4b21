# sddt::robot: kinematic arms (the Panda, URDF chains) and the execution of a policy on them.
# KDL, kdl_parser and urdfdom stay private: the public headers speak Eigen.
sddt_add_library(robot SOURCES arm.cpp execute.cpp execution_io.cpp)
target_include_directories(sddt_robot SYSTEM PRIVATE
  ${SDDT_KDL_INCLUDE_DIR} ${SDDT_KDL_PARSER_INCLUDE_DIR} ${SDDT_URDFDOM_INCLUDE_DIR}
  ${SDDT_CONSOLE_BRIDGE_INCLUDE_DIR})
target_link_libraries(sddt_robot
  PUBLIC sddt_core
  PRIVATE ${SDDT_KDL_PARSER_LIBRARY} ${SDDT_URDFDOM_LIBRARY} ${SDDT_KDL_LIBRARY}
          ${SDDT_CONSOLE_BRIDGE_LIBRARY} nlohmann_json::nlohmann_json)
