cmake_minimum_required(VERSION 3.16)
project(facetrack VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
# dlib's 68-point shape predictor places the model on the face (docs/placement.md).
# OFF builds with the design's packages alone and places by Viola-Jones' eyes.
option(FACETRACK_WITH_DLIB "Build the 68-point landmark placement (Debian's libdlib-dev)" ON)
include(FacetrackDependencies)  # find_package of every dependency, one place
include(FacetrackHelpers)

option(FACETRACK_BUILD_TESTS "Build the Catch2 test suite" ON)
option(FACETRACK_BUILD_TOOLS "Build the command-line tools" ON)
option(FACETRACK_FUZZ "Build the libFuzzer targets of test/fuzz (clang only; scripts/fuzz.sh)" OFF)
set(FACETRACK_SANITIZE "" CACHE STRING
    "Sanitizers for every target, as -fsanitize= takes them, e.g. address,undefined (scripts/sanitize.sh)")

# Sanitizers apply to the whole build, so that no object goes uninstrumented.
if(FACETRACK_SANITIZE)
  set(FACETRACK_SANITIZE_FLAGS -fsanitize=${FACETRACK_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_compile_options(${FACETRACK_SANITIZE_FLAGS})
  # Eigen's headers stop trusting malloc's alignment under ASan, but Debian's
  # libceres (not sanitized) trusts it: without this, memory Ceres allocates
  # is freed by our code as if Eigen had aligned it by hand.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
  # What a consumer of this build (examples/, built by the tests) must compile and link with.
  set(FACETRACK_CONSUMER_FLAGS ${FACETRACK_SANITIZE_FLAGS} -DEIGEN_MALLOC_ALREADY_ALIGNED=1)
  add_link_options(${FACETRACK_SANITIZE_FLAGS})
endif()
if(FACETRACK_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FACETRACK_FUZZ needs clang (CXX=clang++): libFuzzer is part of clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

# Where the tools look for ../shared/data when --data_dir is not given: next to
# the source tree, so a clone beside shared/ works without flags.
get_filename_component(FACETRACK_DEFAULT_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared/data" ABSOLUTE)
set(FACETRACK_DEFAULT_DATA_DIR "${FACETRACK_DEFAULT_DATA_DIR}" CACHE PATH
    "Default data folder of the tools (the CANDIDE-3 model, videos, faces)")

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")

add_subdirectory(core)
add_subdirectory(solvers)
add_subdirectory(trackers)
if(FACETRACK_BUILD_TOOLS)
  add_subdirectory(tools)
endif()
if(FACETRACK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(test)
endif()
if(FACETRACK_FUZZ)
  add_subdirectory(test/fuzz)
endif()

# Installation: libraries, headers and an exported package for find_package(facetrack).
include(CMakePackageConfigHelpers)
install(EXPORT facetrackTargets
        NAMESPACE facetrack::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/facetrack)
configure_package_config_file(cmake/facetrackConfig.cmake.in
                              "${CMAKE_CURRENT_BINARY_DIR}/facetrackConfig.cmake"
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/facetrack)
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/facetrackConfigVersion.cmake"
                                 COMPATIBILITY SameMinorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/facetrackConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/facetrackConfigVersion.cmake"
              cmake/FacetrackDependencies.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/facetrack)
