#pragma once

#include <cmath>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <glog/logging.h>

#include <facetrack/core/image_sampling.h>

namespace facetrack {

// The eyebrow's shape-constrained template error (thesis eq. 45 to 48) for
// three parts (the two corners and the middle) that move vertically in the
// rectified eyebrow image. Parameter block displacement (3): each part's
// vertical offset from its initial place, rectified pixels (down positive),
// in the order outer, middle, inner. Residuals (3 * patch pixels): for each
// part, sqrt(w_i) (eq. 45, 46) times the zero-mean patch of the rectified
// image at the displaced part minus the part's zero-mean template, divided by
// the template's spread; w_i = 1 + c Int_i, with Int_i (eq. 47) the squared
// half deviation from the straight (180 degree) eyebrow at part i. The
// corners' mirrored neighbour (section 4.3.3) makes their angle always 180
// degrees, so only the middle part carries the constraint. The deviation is
// computed with atan2 rather than acos, which has no derivative at 180 degrees.
class EyebrowCost {
 public:
  static constexpr int kParts = 3;

  // image: the rectified eyebrow (CV_32FC1), held by reference (it must
  // outlive the solve). centres: the parts' initial centres (column, row).
  // templates: the parts' initial patches (CV_32FC1, all the same size).
  EyebrowCost(const cv::Mat& image, const std::vector<Eigen::Vector2d>& centres, const std::vector<cv::Mat>& templates,
              double shape_weight)
      : image_(image), centres_(centres), shape_weight_(shape_weight) {
    // Programmer errors (LOG(FATAL): no CHECK macro in headers that tests include).
    if (centres.size() != kParts || templates.size() != kParts) LOG(FATAL) << "EyebrowCost needs 3 parts";
    patch_w_ = templates[0].cols;
    patch_h_ = templates[0].rows;
    for (const cv::Mat& t : templates) {
      if (t.type() != CV_32FC1 || t.cols != patch_w_ || t.rows != patch_h_) {
        LOG(FATAL) << "EyebrowCost templates must be CV_32FC1 patches of one size";
      }
      std::vector<double> values(t.begin<float>(), t.end<float>());
      double mean = 0.0;
      for (double v : values) mean += v;
      mean /= values.size();
      double ss = 0.0;
      for (double& v : values) {
        v -= mean;
        ss += v * v;
      }
      const double spread = std::sqrt(ss / values.size());
      templates_.push_back(values);
      inverse_spread_.push_back(1.0 / std::max(1.0, spread));
    }
  }

  int num_residuals() const { return kParts * patch_w_ * patch_h_; }
  int NumResiduals() const { return num_residuals(); }  // For ceres::TinySolverAutoDiffFunction (solvers/solve.h).

  template <typename T>
  bool operator()(const T* const displacement, T* residual) const {
    using std::atan2;
    using std::sqrt;
    // The parts at their displaced places.
    Eigen::Matrix<T, 2, 1> p[kParts];
    for (int i = 0; i < kParts; ++i) {
      p[i] = Eigen::Matrix<T, 2, 1>(T(centres_[i].x()), T(centres_[i].y()) + displacement[i]);
    }
    // eq. 47 at the middle part: the deviation from a straight line.
    const Eigen::Matrix<T, 2, 1> a = p[0] - p[1];
    const Eigen::Matrix<T, 2, 1> b = p[1] - p[2];  // Opposite to p[2] - p[1]: parallel to a when straight.
    const T deviation = atan2(a.x() * b.y() - a.y() * b.x(), a.x() * b.x() + a.y() * b.y());
    const T bend = deviation / T(2.0);
    const T weights[kParts] = {T(1.0), T(1.0) + T(shape_weight_) * bend * bend, T(1.0)};  // eq. 46
    const int n = patch_w_ * patch_h_;
    for (int i = 0; i < kParts; ++i) {
      // The patch centred on the displaced part, bilinear, zero-mean.
      T* r = residual + i * n;
      T mean(0.0);
      const double x0 = centres_[i].x() - (patch_w_ - 1) / 2.0;
      const double y0 = centres_[i].y() - (patch_h_ - 1) / 2.0;
      for (int row = 0; row < patch_h_; ++row) {
        for (int col = 0; col < patch_w_; ++col) {
          r[row * patch_w_ + col] = SampleBilinear(image_, T(x0 + col), T(y0 + row) + displacement[i]);
          mean += r[row * patch_w_ + col];
        }
      }
      mean /= T(n);
      const T scale = sqrt(weights[i]) * T(inverse_spread_[i]);  // eq. 45: sqrt(w_i) |I(a_i) - I_i|
      for (int k = 0; k < n; ++k) r[k] = (r[k] - mean - T(templates_[i][k])) * scale;
    }
    return true;
  }

  // Ownership passes to the ceres::Problem.
  static ceres::CostFunction* Create(const cv::Mat& image, const std::vector<Eigen::Vector2d>& centres,
                                     const std::vector<cv::Mat>& templates, double shape_weight) {
    auto* functor = new EyebrowCost(image, centres, templates, shape_weight);
    const int residuals = functor->num_residuals();
    return new ceres::AutoDiffCostFunction<EyebrowCost, ceres::DYNAMIC, kParts>(functor, residuals);
  }

 private:
  const cv::Mat image_;
  const std::vector<Eigen::Vector2d> centres_;
  std::vector<std::vector<double>> templates_;
  std::vector<double> inverse_spread_;
  const double shape_weight_;
  int patch_w_ = 0;
  int patch_h_ = 0;
};

}  // namespace facetrack
