facetrack_test(trackers_test main.cc landmark_fit_test.cc)
target_link_libraries(trackers_test PRIVATE facetrack::trackers)
