# libFuzzer targets (configure with clang and -DFACETRACK_FUZZ=ON; scripts/fuzz.sh
# builds and runs them for a bounded time on the seed corpus beside them).
function(facetrack_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  facetrack_warnings(${name})
endfunction()

facetrack_fuzzer(fuzz_wfm_parser wfm_parser_fuzzer.cc facetrack::core)
facetrack_fuzzer(fuzz_tracking_csv tracking_csv_fuzzer.cc facetrack_tools_common)
