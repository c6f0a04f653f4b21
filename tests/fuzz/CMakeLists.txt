# libFuzzer targets for the scene, camera and sketch readers (SDDT_FUZZ=ON, clang only). They
# compile the reader sources themselves with coverage instrumentation and ASan + UBSan instead of
# linking the (uninstrumented) sddt library. See README.md for how to run them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "SDDT_FUZZ needs clang for libFuzzer: configure with "
                      "CC=clang CXX=clang++ (Debian: clang and libclang-rt-14-dev)")
endif()

set(SDDT_FUZZ_FLAGS -fsanitize=address,undefined -fno-sanitize-recover=undefined
                    -fno-omit-frame-pointer -g)
set(SDDT_FUZZ_READER_SOURCES
    ${PROJECT_SOURCE_DIR}/geometry/camera.cpp
    ${PROJECT_SOURCE_DIR}/geometry/camera_io.cpp
    ${PROJECT_SOURCE_DIR}/geometry/input_file.cpp
    ${PROJECT_SOURCE_DIR}/geometry/projector.cpp
    ${PROJECT_SOURCE_DIR}/geometry/reader_fields.cpp
    ${PROJECT_SOURCE_DIR}/geometry/scene_io.cpp)
set(SDDT_FUZZ_TARGETS scene camera)
if(EXISTS ${PROJECT_SOURCE_DIR}/geometry/sketch_io.cpp)
  list(APPEND SDDT_FUZZ_READER_SOURCES ${PROJECT_SOURCE_DIR}/geometry/sketch_io.cpp
       ${PROJECT_SOURCE_DIR}/src/core/atomic_file.cpp)
  list(APPEND SDDT_FUZZ_TARGETS sketch)
endif()

add_library(sddt_fuzz_readers STATIC ${SDDT_FUZZ_READER_SOURCES})
target_include_directories(sddt_fuzz_readers
  PUBLIC ${PROJECT_SOURCE_DIR}/include/core ${PROJECT_SOURCE_DIR}/include/geometry)
target_include_directories(sddt_fuzz_readers SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
target_compile_options(sddt_fuzz_readers PRIVATE -fsanitize=fuzzer-no-link ${SDDT_FUZZ_FLAGS})
target_link_libraries(sddt_fuzz_readers
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Boost::boost ${OpenCV_LIBS})

foreach(name IN LISTS SDDT_FUZZ_TARGETS)
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${SDDT_FUZZ_FLAGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer ${SDDT_FUZZ_FLAGS})
  target_link_libraries(fuzz_${name} PRIVATE sddt_fuzz_readers)
endforeach()

# The command line's number parsing: numbers.cpp compiled alone (CLI11 is header-only; the body
# converts the accepted text with CLI11's own conversion).
add_executable(fuzz_cli_numbers cli_numbers_fuzz.cpp ${PROJECT_SOURCE_DIR}/src/cli/numbers.cpp)
target_include_directories(fuzz_cli_numbers PRIVATE ${PROJECT_SOURCE_DIR}/src/cli)
target_compile_options(fuzz_cli_numbers PRIVATE -fsanitize=fuzzer ${SDDT_FUZZ_FLAGS})
target_link_options(fuzz_cli_numbers PRIVATE -fsanitize=fuzzer ${SDDT_FUZZ_FLAGS})
target_link_libraries(fuzz_cli_numbers PRIVATE CLI11::CLI11)

# The model reader and what a loaded model computes (policy, cycle, rollout, Floquet): the core
# sources compiled alone, instrumented like the readers above.
add_library(sddt_fuzz_core STATIC
    ${PROJECT_SOURCE_DIR}/src/core/atomic_file.cpp ${PROJECT_SOURCE_DIR}/src/core/base_system.cpp
    ${PROJECT_SOURCE_DIR}/src/core/floquet.cpp ${PROJECT_SOURCE_DIR}/src/core/inn.cpp
    ${PROJECT_SOURCE_DIR}/src/core/model_io.cpp ${PROJECT_SOURCE_DIR}/src/core/policy.cpp
    ${PROJECT_SOURCE_DIR}/src/core/rollout.cpp)
target_include_directories(sddt_fuzz_core PUBLIC ${PROJECT_SOURCE_DIR}/include/core)
target_compile_options(sddt_fuzz_core PRIVATE -fsanitize=fuzzer-no-link ${SDDT_FUZZ_FLAGS})
target_link_libraries(sddt_fuzz_core
  PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json Boost::boost)
add_executable(fuzz_model model_fuzz.cpp)
target_compile_options(fuzz_model PRIVATE -fsanitize=fuzzer ${SDDT_FUZZ_FLAGS})
target_link_options(fuzz_model PRIVATE -fsanitize=fuzzer ${SDDT_FUZZ_FLAGS})
target_link_libraries(fuzz_model PRIVATE sddt_fuzz_core)
