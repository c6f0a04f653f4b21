# A project outside the tree that uses an installed sddt: find_package(sddt), then
#   consumer       links the umbrella sddt::sddt (every room);
#   consumer_core  links sddt::core alone, as a robot controller would (run.sh checks with ldd
#                  that no solver, CGAL or OpenCV library comes with it).
cmake_minimum_required(VERSION 3.20)
project(sddt_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sddt REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE sddt::sddt)
add_executable(consumer_core consumer_core.cpp)
target_link_libraries(consumer_core PRIVATE sddt::core)
