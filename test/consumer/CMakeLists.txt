# An embedder's project: finds the installed facetrack and links its libraries.
cmake_minimum_required(VERSION 3.16)
project(facetrack_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(facetrack 0.1 REQUIRED)
add_executable(consumer main.cc)
target_link_libraries(consumer PRIVATE facetrack::trackers)
