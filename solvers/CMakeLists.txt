facetrack_library(NAME solvers
  HEADERS deformable_point_cost.h solve.h
  SOURCES solve.cc)
target_link_libraries(facetrack_solvers PUBLIC facetrack::core Ceres::ceres Eigen3::Eigen PRIVATE glog::glog)
