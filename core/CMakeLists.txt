facetrack_library(NAME core
  HEADERS camera.h candide_model.h data_dir.h frontal_raster.h image_sampling.h image_scale.h landmarks.h option_check.h pose.h
          scalar.h wfm_parser.h
  SOURCES camera.cc candide_model.cc data_dir.cc frontal_raster.cc landmarks.cc option_check.cc wfm_parser.cc)
target_link_libraries(facetrack_core PUBLIC Eigen3::Eigen opencv_core glog::glog)
