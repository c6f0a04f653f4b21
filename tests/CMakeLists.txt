find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB SDDT_TEST_SOURCES CONFIGURE_DEPENDS *_test.cpp testing/*.cpp)
add_executable(sddt_tests ${SDDT_TEST_SOURCES})
target_include_directories(sddt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(sddt_tests PRIVATE ${SDDT_WARNINGS})
target_compile_definitions(sddt_tests PRIVATE
  SDDT_CLI_PATH="$<TARGET_FILE:sddt_cli>"
  SDDT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(sddt_tests PRIVATE sddt sddt_fit_internal sddt_cli_framework GTest::gtest GTest::gtest_main nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS}
                      ${OpenCV_LIBS})
target_include_directories(sddt_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
add_dependencies(sddt_tests sddt_cli sddt_viz_cli sddt_robot_cli sddt_bench_cli)
gtest_discover_tests(sddt_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 900)

# The interactive sketch window driven under Xvfb with xdotool (skipped when they are missing).
add_test(NAME sketch_window
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sketch_window_test.sh $<TARGET_FILE:sddt_cli>)
set_tests_properties(sketch_window PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# find_package(sddt) from an installed tree, in a project of its own (a sanitized library would
# need the sanitizer runtime in the consumer too, so that build skips it).
if(NOT SDDT_SANITIZE)
  set(installed_python "")
  if(SDDT_WITH_PYTHON)
    set(installed_python ${SDDT_PYTHON_EXECUTABLE})
  endif()
  add_test(NAME install_consumer
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer/run.sh ${PROJECT_BINARY_DIR}
                   ${installed_python})
  set_tests_properties(install_consumer PROPERTIES TIMEOUT 600)
endif()

# The Python package (src/python) with pytest, on the interpreter it is built for, from the build
# tree. In the sanitized build the interpreter (not itself sanitized) gets the sanitizer runtimes
# preloaded and leak detection off (the interpreter's own allocations at exit are not ours); the
# Dask test is left to the release build there (worker processes under ASan add minutes, not
# coverage of our code).
if(SDDT_WITH_PYTHON)
  set(python_env "PYTHONPATH=${PROJECT_BINARY_DIR}/python" "SDDT_CLI=$<TARGET_FILE:sddt_cli>"
                 "SDDT_SOURCE_DIR=${PROJECT_SOURCE_DIR}" "PYTHONDONTWRITEBYTECODE=1")
  set(python_suites sddt dask_bench)
  if(SDDT_SANITIZE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE asan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so
                    OUTPUT_VARIABLE ubsan_runtime OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND python_env "LD_PRELOAD=${asan_runtime}:${ubsan_runtime}"
                "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
    set(python_suites sddt)
  endif()
  foreach(suite ${python_suites})
    add_test(NAME python_${suite}
             COMMAND ${SDDT_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                     ${CMAKE_CURRENT_SOURCE_DIR}/python/test_${suite}.py)
    set_tests_properties(python_${suite} PROPERTIES ENVIRONMENT "${python_env}" TIMEOUT 1500)
  endforeach()
endif()
