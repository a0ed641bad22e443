# The libraries' dependencies, as Debian 12 ships them. Included by the build
# and by the installed facetrackConfig.cmake, so an embedder finds the same.
# Versions: OpenCV 4.6, Eigen 3.4, Ceres 2.1, glog 0.6.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc video objdetect)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres 2 REQUIRED)
find_package(glog REQUIRED)
# dlib 19.24 (libdlib-dev), only when FACETRACK_WITH_DLIB: the installed
# package records how it was built.
if(FACETRACK_WITH_DLIB)
  find_package(dlib 19 REQUIRED)
endif()
