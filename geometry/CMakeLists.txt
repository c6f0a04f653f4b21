# sddt::geometry: every curve preparation step, admissibility, distances (the only CGAL user),
# cameras, the projector and silhouettes (OpenCV core, imgproc, calib3d; imgcodecs and videoio
# to read images). No highgui.
sddt_add_library(geometry SOURCES
  admissibility.cpp camera.cpp camera_io.cpp polyline_distance.cpp projector.cpp silhouette.cpp
  sketch_io.cpp sketch_prep.cpp)
target_link_libraries(sddt_geometry
  PUBLIC sddt_core
  PRIVATE CGAL::CGAL Boost::boost nlohmann_json::nlohmann_json
          opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d)
target_include_directories(sddt_geometry SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
