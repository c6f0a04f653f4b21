# sddt::geometry: every curve preparation step, admissibility, distances (the only CGAL user),
# cameras, the projector and silhouettes (OpenCV core, imgproc, calib3d; imgcodecs and videoio
# to read images). No highgui.
sddt_add_library(geometry SOURCES
  admissibility.cpp camera.cpp camera_io.cpp crossings.cpp image_read.cpp input_file.cpp
  polyline_distance.cpp projector.cpp reader_fields.cpp scene_io.cpp silhouette.cpp sketch_input.cpp
  sketch_io.cpp sketch_prep.cpp stroke_repair.cpp)
target_link_libraries(sddt_geometry
  PUBLIC sddt_core
  PRIVATE CGAL::CGAL Boost::boost nlohmann_json::nlohmann_json
          opencv_core opencv_imgproc opencv_imgcodecs opencv_videoio opencv_calib3d)
target_include_directories(sddt_geometry PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_include_directories(sddt_geometry SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# internal/: headers that speak OpenCV (the image reader), for sddt::viz in this tree; never
# installed, so a consumer of the package sees Eigen-only headers.
add_library(sddt_geometry_internal INTERFACE)
target_include_directories(sddt_geometry_internal INTERFACE
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>)
target_link_libraries(sddt_geometry_internal INTERFACE sddt_geometry)
