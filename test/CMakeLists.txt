find_package(Catch2 2 REQUIRED)
include(Catch)

# facetrack_test(<name> <sources...>): one Catch2 executable, its cases
# registered with CTest one by one. The tests read the shared data folder.
function(facetrack_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE Catch2::Catch2)
  target_compile_definitions(${name} PRIVATE FACETRACK_TEST_DATA_DIR="${FACETRACK_DEFAULT_DATA_DIR}")
  facetrack_warnings(${name})
  catch_discover_tests(${name} TEST_PREFIX "${name}:")
endfunction()

add_subdirectory(core)
add_subdirectory(solvers)
add_subdirectory(trackers)
if(FACETRACK_BUILD_TOOLS)
  add_subdirectory(tools)
endif()

# An embedder's project, configured against the installed tree (test/consumer).
add_test(NAME consumer_find_package
         COMMAND ${CMAKE_COMMAND}
                 -DFACETRACK_BINARY_DIR=${PROJECT_BINARY_DIR}
                 -DCONSUMER_SOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
                 -DMODEL=${FACETRACK_DEFAULT_DATA_DIR}/models/candide3.wfm
                 "-DCONSUMER_FLAGS=${FACETRACK_CONSUMER_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer_find_package PROPERTIES TIMEOUT 600)
