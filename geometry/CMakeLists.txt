# sddt::geometry: every curve preparation step, admissibility, distances (the only CGAL user),
# cameras, the projector and silhouettes (OpenCV core, imgproc, calib3d; imgcodecs and videoio
# to read and write images, through the codecs module below). No highgui.
sddt_add_library(geometry SOURCES
  admissibility.cpp camera.cpp camera_io.cpp codecs.cpp crossings.cpp image_read.cpp input_file.cpp
  polyline_distance.cpp projector.cpp reader_fields.cpp scene_io.cpp silhouette.cpp sketch_input.cpp
  sketch_io.cpp sketch_prep.cpp stroke_repair.cpp jitter.cpp)
target_link_libraries(sddt_geometry
  PUBLIC sddt_core
  PRIVATE CGAL::CGAL Boost::boost nlohmann_json::nlohmann_json
          opencv_core opencv_imgproc opencv_calib3d ${CMAKE_DL_LIBS})
target_include_directories(sddt_geometry PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_compile_definitions(sddt_geometry PRIVATE
  SDDT_CODECS_INSTALLED_PATH="${CMAKE_INSTALL_FULL_LIBDIR}/libsddt_codecs.so")
target_include_directories(sddt_geometry SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})

# libsddt_codecs.so: OpenCV's imgcodecs and videoio (about 200 libraries with FFmpeg and GDAL),
# dlopen'ed by codecs.cpp when an image is first read or written, so the other commands start
# without them (internal/codecs.hpp). Built beside libsddt_geometry, installed beside it.
add_library(sddt_codecs MODULE codecs/codecs_module.cpp)
target_link_libraries(sddt_codecs PRIVATE opencv_core opencv_imgcodecs opencv_videoio)
target_include_directories(sddt_codecs PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/internal)
target_include_directories(sddt_codecs SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(sddt_codecs PRIVATE ${SDDT_WARNINGS})
set_target_properties(sddt_codecs PROPERTIES CXX_VISIBILITY_PRESET hidden)
add_dependencies(sddt_geometry sddt_codecs)  # whatever links geometry can read images

# internal/: headers that speak OpenCV (the image reader), for sddt::viz in this tree; never
# installed, so a consumer of the package sees Eigen-only headers.
add_library(sddt_geometry_internal INTERFACE)
target_include_directories(sddt_geometry_internal INTERFACE
                           $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/internal>)
target_link_libraries(sddt_geometry_internal INTERFACE sddt_geometry)
