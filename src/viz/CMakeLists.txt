# sddt::viz: the figures, the camera overlay and (SDDT_WITH_GUI) the interactive sketch window.
# Images are read by sddt::geometry's reader (sddt_geometry_internal: a build-tree-only header).
set(SDDT_VIZ_SOURCES
  axes.cpp figure_trajectories.cpp figures_surface.cpp image_io.cpp info_panel.cpp overlay.cpp
  plot.cpp figure_robot.cpp)
set(SDDT_VIZ_OPENCV opencv_core opencv_imgproc)  # image files: geometry's codecs module
if(SDDT_WITH_GUI)
  list(APPEND SDDT_VIZ_SOURCES plot_window.cpp)
  list(APPEND SDDT_VIZ_OPENCV opencv_highgui)
endif()
sddt_add_library(viz SOURCES ${SDDT_VIZ_SOURCES})
target_link_libraries(sddt_viz PUBLIC sddt_fit sddt_geometry sddt_core
                      PRIVATE $<BUILD_INTERFACE:sddt_geometry_internal>
                              nlohmann_json::nlohmann_json ${SDDT_VIZ_OPENCV})
target_include_directories(sddt_viz SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(SDDT_WITH_GUI)
  target_compile_definitions(sddt_viz PRIVATE SDDT_WITH_GUI=1)
endif()
