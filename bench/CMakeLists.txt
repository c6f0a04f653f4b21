# The experiment harness `sddt-bench` (always built: `sddt bench` runs it) and, when Google
# Benchmark is present and SDDT_BUILD_BENCHMARKS is on, the kernel benchmarks *_bench.cpp.
# The harness's work (dataset, tasks, results table, summary) is a static, position-independent
# library, so the Python module's bench_run (bench/dask_bench.py) runs the same code as the
# command; the commands themselves (bench, bench-merge) are the program.
add_library(sddt_bench_harness STATIC harness/csv.cpp harness/dataset.cpp harness/results.cpp
            harness/runner.cpp harness/summary.cpp)
set_target_properties(sddt_bench_harness PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(sddt_bench_harness PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/harness)
target_compile_options(sddt_bench_harness PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_bench_harness PUBLIC sddt_fit sddt_geometry sddt_core
                      PRIVATE nlohmann_json::nlohmann_json)
add_executable(sddt_bench_cli harness/main.cpp harness/bench_command.cpp
               harness/merge_command.cpp)
set_target_properties(sddt_bench_cli PROPERTIES OUTPUT_NAME sddt-bench
                      RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
target_compile_options(sddt_bench_cli PRIVATE ${SDDT_WARNINGS})
target_link_libraries(sddt_bench_cli PRIVATE sddt_bench_harness sddt_cli_framework
                      nlohmann_json::nlohmann_json)
add_dependencies(sddt_cli sddt_bench_cli)

if(NOT SDDT_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark QUIET)
if(NOT benchmark_FOUND)
  message(WARNING "sddt: Google Benchmark not found (Debian package 'libbenchmark-dev'); "
                  "benchmarks are not built.")
  return()
endif()
file(GLOB SDDT_BENCH_SOURCES CONFIGURE_DEPENDS *_bench.cpp)
foreach(src ${SDDT_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_compile_options(${name} PRIVATE ${SDDT_WARNINGS})
  # The benchmarks that fit the dataset's shapes read them from the source tree.
  target_compile_definitions(${name} PRIVATE SDDT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(${name} PRIVATE sddt_fit_internal sddt_fit sddt_robot sddt_geometry sddt_core
                        benchmark::benchmark)
endforeach()
