# The examples, built against an installed facetrack:
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<facetrack's install prefix>
#   cmake --build build-examples
cmake_minimum_required(VERSION 3.16)
project(facetrack_examples LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
find_package(facetrack 0.1 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS videoio)
add_executable(track_video track_video.cc)
target_link_libraries(track_video PRIVATE facetrack::trackers opencv_videoio)
