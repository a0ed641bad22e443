facetrack_library(NAME solvers
  HEADERS deformable_point_cost.h eyebrow_cost.h point_registration_cost.h robust_residual.h
          solve.h solve_options.h template_cost.h zssd_normalization.h
  SOURCES solve.cc)
target_link_libraries(facetrack_solvers PUBLIC facetrack::core Ceres::ceres Eigen3::Eigen PRIVATE glog::glog)
