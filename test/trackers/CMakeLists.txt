facetrack_test(trackers_test main.cc landmark_fit_test.cc placement_test.cc focal_estimator_test.cc head_tracker_test.cc
               feature_tracker_test.cc)
# The tracker tests render frames in memory with the sequence generator.
target_link_libraries(trackers_test PRIVATE facetrack::trackers facetrack_synth)
