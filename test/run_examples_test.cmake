# An embedder's view: installs the build into WORK_DIR/install, configures
# and builds the examples (EXAMPLES_SOURCE_DIR) against the installed tree
# alone, and runs track_video on 30 frames of VIDEO with MODEL. The list
# CONSUMER_FLAGS, when given, is added to their compile and link flags (a
# sanitized build's consumer needs its sanitizers too).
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
string(REPLACE ";" " " consumer_flags "${CONSUMER_FLAGS}")
run(${CMAKE_COMMAND} -S "${EXAMPLES_SOURCE_DIR}" -B "${WORK_DIR}/examples" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${WORK_DIR}/install" "-DCMAKE_CXX_FLAGS=${consumer_flags}"
    "-DCMAKE_EXE_LINKER_FLAGS=${consumer_flags}")
run(${CMAKE_COMMAND} --build "${WORK_DIR}/examples")
# A Pipeline built by an embedder tracks a sample video in every frame.
run("${WORK_DIR}/examples/track_video" "${MODEL}" "${VIDEO}" 30)
if(NOT last_output MATCHES "frame 1: .*\\(placed\\).*track_video: 30 frames, 30 with a pose")
  message(FATAL_ERROR "unexpected track_video output")
endif()
