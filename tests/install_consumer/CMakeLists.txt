# A project outside the tree that uses an installed sddt: find_package(sddt), link sddt::sddt.
cmake_minimum_required(VERSION 3.20)
project(sddt_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(sddt REQUIRED)
add_executable(consumer consumer.cpp)
target_link_libraries(consumer PRIVATE sddt::sddt)
