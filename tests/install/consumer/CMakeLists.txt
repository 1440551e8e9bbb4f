# A program of someone else's that uses an installed mrtmp through find_package: the
# DDS-free motion library, as a planner of another project would (tests/install).
cmake_minimum_required(VERSION 3.22)
project(mrtmp_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
find_package(mrtmp 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE mrtmp::motion)
