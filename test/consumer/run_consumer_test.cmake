# Installs the build into WORK_DIR/install, configures and builds the consumer
# project against it, and runs it on MODEL. The list CONSUMER_FLAGS, when
# given, is added to the consumer's compile and link flags.
file(REMOVE_RECURSE "${WORK_DIR}")
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE status OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message("${out}${err}")
  if(NOT status EQUAL 0)
    message(FATAL_ERROR "failed (${status}): ${ARGN}")
  endif()
  set(last_output "${out}" PARENT_SCOPE)
endfunction()
run(${CMAKE_COMMAND} --install "${FACETRACK_BINARY_DIR}" --prefix "${WORK_DIR}/install")
# CONSUMER_FLAGS: the sanitizer flags of a sanitized build, which its consumer needs too.
string(REPLACE ";" " " consumer_flags "${CONSUMER_FLAGS}")
run(${CMAKE_COMMAND} -S "${CONSUMER_SOURCE_DIR}" -B "${WORK_DIR}/build" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${WORK_DIR}/install" "-DCMAKE_CXX_FLAGS=${consumer_flags}"
    "-DCMAKE_EXE_LINKER_FLAGS=${consumer_flags}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/build")
run("${WORK_DIR}/build/consumer" "${MODEL}")
if(NOT last_output MATCHES "consumer: 113 vertices, 184 triangles; vertex 17 at \\(333.0, 212.2\\); fit options valid")
  message(FATAL_ERROR "unexpected consumer output")
endif()
