facetrack_library(NAME trackers
  HEADERS eyebrow_tracker.h face_initializer.h focal_estimator.h grey_frame.h head_template.h landmark_detector.h landmark_fit.h mouth_tracker.h optical_flow_tracker.h
          pipeline.h rectified_image.h template_tracker.h
  SOURCES eyebrow_tracker.cc face_initializer.cc focal_estimator.cc grey_frame.cc head_template.cc landmark_detector.cc landmark_fit.cc mouth_tracker.cc
          optical_flow_tracker.cc pipeline.cc rectified_image.cc template_tracker.cc)
target_link_libraries(facetrack_trackers PUBLIC facetrack::core facetrack::solvers opencv_core opencv_imgproc
                                          opencv_video opencv_objdetect PRIVATE glog::glog)
# The 68-point predictor: dlib's, or a stand-in that says it was not built.
if(FACETRACK_WITH_DLIB)
  target_sources(facetrack_trackers PRIVATE landmark_detector_dlib.cc)
  target_link_libraries(facetrack_trackers PRIVATE dlib::dlib)
else()
  target_sources(facetrack_trackers PRIVATE landmark_detector_none.cc)
endif()
