facetrack_library(NAME trackers
  HEADERS landmark_fit.h
  SOURCES landmark_fit.cc)
target_link_libraries(facetrack_trackers PUBLIC facetrack::core facetrack::solvers opencv_core opencv_imgproc
                                          opencv_video opencv_objdetect PRIVATE glog::glog)
