facetrack_library(NAME trackers
  HEADERS eyebrow_tracker.h face_initializer.h focal_estimator.h head_template.h landmark_fit.h mouth_tracker.h optical_flow_tracker.h
          pipeline.h rectified_image.h template_tracker.h
  SOURCES eyebrow_tracker.cc face_initializer.cc focal_estimator.cc head_template.cc landmark_fit.cc mouth_tracker.cc
          optical_flow_tracker.cc pipeline.cc rectified_image.cc template_tracker.cc)
target_link_libraries(facetrack_trackers PUBLIC facetrack::core facetrack::solvers opencv_core opencv_imgproc
                                          opencv_video opencv_objdetect PRIVATE glog::glog)
