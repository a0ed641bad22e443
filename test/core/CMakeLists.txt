facetrack_test(core_test
  main.cc camera_test.cc candide_model_test.cc data_dir_test.cc frontal_raster_test.cc image_sampling_test.cc
  image_scale_test.cc pose_test.cc
  option_check_test.cc wfm_parser_test.cc)
target_link_libraries(core_test PRIVATE facetrack::core Ceres::ceres opencv_calib3d opencv_imgproc)
