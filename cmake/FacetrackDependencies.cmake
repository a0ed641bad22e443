# The libraries' dependencies, as Debian 12 ships them. Included by the build
# and by the installed facetrackConfig.cmake, so an embedder finds the same.
# Versions: OpenCV 4.6, Eigen 3.4, Ceres 2.1, glog 0.6.
#
# In the build a missing one stops the configuration; from the installed
# config it is find_dependency's, so that find_package(facetrack) fails (or,
# QUIET, stays quiet) naming it.
macro(facetrack_find_dependency name)
  if(FACETRACK_FROM_INSTALLED_CONFIG)
    find_dependency(${name} ${ARGN})
  else()
    find_package(${name} ${ARGN})
    if(NOT ${name}_FOUND)
      message(FATAL_ERROR "facetrack needs ${name} (scripts/setup.sh installs the Debian packages)")
    endif()
  endif()
endmacro()
facetrack_find_dependency(OpenCV 4 COMPONENTS core imgproc video objdetect)
facetrack_find_dependency(Eigen3 3.3 NO_MODULE)
facetrack_find_dependency(Ceres 2)
facetrack_find_dependency(glog)
# dlib 19.24 (libdlib-dev), only when FACETRACK_WITH_DLIB: the installed
# package records how it was built.
if(FACETRACK_WITH_DLIB)
  facetrack_find_dependency(dlib 19)
endif()
