# Only the tools read and write images and videos, and parse flags.
facetrack_include_prefix(tools)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs videoio)
find_package(gflags REQUIRED)
find_package(Threads REQUIRED)  # FrameSource's decoding-ahead thread

# Code shared by the executables only: file formats, drawing, flags.
add_library(facetrack_tools_common STATIC
  common/data_flags.h common/data_flags.cc
  common/draw.h common/draw.cc
  common/cli.h common/cli.cc
  common/csv.h common/csv.cc
  common/landmarks_io.h common/landmarks_io.cc
  common/frame_source.h common/frame_source.cc)
target_link_libraries(facetrack_tools_common PUBLIC facetrack::core facetrack::trackers opencv_imgproc opencv_imgcodecs opencv_videoio
                                             gflags Threads::Threads)
target_compile_definitions(facetrack_tools_common PRIVATE
  FACETRACK_DEFAULT_DATA_DIR="${FACETRACK_DEFAULT_DATA_DIR}" FACETRACK_VERSION="${PROJECT_VERSION}")
facetrack_warnings(facetrack_tools_common)

# The synthetic sequence generator as a library, for facetrack-synth and for
# the tests that render frames in memory.
add_library(facetrack_synth STATIC
  synth/head_renderer.h synth/head_renderer.cc
  synth/sequence.h synth/sequence.cc)
target_link_libraries(facetrack_synth PUBLIC facetrack_tools_common facetrack::trackers opencv_imgproc opencv_imgcodecs
                                       glog::glog)
facetrack_warnings(facetrack_synth)

# The evaluator's measures and plots, for facetrack-eval and its tests.
add_library(facetrack_eval STATIC eval/evaluate.h eval/evaluate.cc eval/plot.h eval/plot.cc)
target_link_libraries(facetrack_eval PUBLIC facetrack_tools_common opencv_imgproc)
facetrack_warnings(facetrack_eval)

# Tracking inputs to files, for facetrack-track and facetrack-bench: one
# input (track_one), batches of them (batch), the stage flags, timing tables.
add_library(facetrack_track STATIC
  track/track_one.h track/track_one.cc
  track/batch.h track/batch.cc
  track/pipeline_flags.h track/pipeline_flags.cc
  track/timings.h track/timings.cc)
target_link_libraries(facetrack_track PUBLIC facetrack_tools_common facetrack_eval facetrack::trackers opencv_videoio
                                              gflags)
facetrack_warnings(facetrack_track)

# facetrack_tool(<name> <source>): an executable build/bin/<name>.
function(facetrack_tool name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE facetrack_tools_common facetrack::trackers gflags glog::glog)
  facetrack_warnings(${name})
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

facetrack_tool(facetrack-model model_main.cc)
target_link_libraries(facetrack-model PRIVATE facetrack_synth)
facetrack_tool(facetrack-synth synth_main.cc)
target_link_libraries(facetrack-synth PRIVATE facetrack_synth opencv_videoio)
facetrack_tool(facetrack-track track_main.cc)
target_link_libraries(facetrack-track PRIVATE facetrack_track)
facetrack_tool(facetrack-eval eval_main.cc)
target_link_libraries(facetrack-eval PRIVATE facetrack_eval)
facetrack_tool(facetrack-bench bench_main.cc)
target_link_libraries(facetrack-bench PRIVATE facetrack_track)
facetrack_tool(facetrack-solver-bench solver_bench_main.cc)
target_link_libraries(facetrack-solver-bench PRIVATE facetrack_synth)
