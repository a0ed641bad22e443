facetrack_library(NAME trackers
  HEADERS face_initializer.h head_template.h landmark_fit.h optical_flow_tracker.h pipeline.h template_tracker.h
  SOURCES face_initializer.cc head_template.cc landmark_fit.cc optical_flow_tracker.cc pipeline.cc template_tracker.cc)
target_link_libraries(facetrack_trackers PUBLIC facetrack::core facetrack::solvers opencv_core opencv_imgproc
                                          opencv_video opencv_objdetect PRIVATE glog::glog)
