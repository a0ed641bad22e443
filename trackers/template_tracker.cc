#include <facetrack/trackers/template_tracker.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include <glog/logging.h>

#include <facetrack/core/option_check.h>
#include <facetrack/solvers/solve.h>
#include <facetrack/solvers/template_cost.h>

namespace facetrack {
namespace {

// (gain - previous) / stddev: the depth gain's prior.
struct DepthGainPrior {
  DepthGainPrior(double previous, double stddev) : previous_(previous), inverse_stddev_(1.0 / stddev) {}
  template <typename T>
  bool operator()(const T* const gain, T* residual) const {
    residual[0] = (gain[0] - T(previous_)) * T(inverse_stddev_);
    return true;
  }
  const double previous_;
  const double inverse_stddev_;
};

// The points with their z multiplied by the model's depth gain (TemplateCost).
std::vector<Eigen::Vector3d> WithDepthGain(std::vector<Eigen::Vector3d> points, double gain) {
  for (Eigen::Vector3d& p : points) p.z() *= gain;
  return points;
}

// The loss of TemplateCost's residuals: its scale is options.loss_contrast
// of the template's intensity spread, in the residual's units (divided by
// sqrt(v), eq. 30).
RobustLoss TemplateLoss(const HeadTemplate& head, const ZssdNormalization& norm,
                        const TemplateTrackerOptions& options) {
  RobustLoss loss;
  loss.kind = options.loss;
  const double template_sd = std::sqrt(head.sum_sq / std::max(1, head.size()));
  loss.scale = std::max(1e-12, options.loss_contrast * template_sd / std::sqrt(norm.v));
  return loss;
}

}  // namespace

bool TemplateTrackerOptions::Check(std::string* error) const {
  return grid.Check(error) &&
         OptionCheck("template", error)
             .Above("outlier_sigma", outlier_sigma, 0.0)
             .AtLeast("depth_gain_stddev", depth_gain_stddev, 0.0)
             .InRange("max_outlier_share", max_outlier_share, 0.0, 0.9)
             .That(loss == RobustLoss::Kind::kNone || loss_contrast > 0.0,
                   "loss_contrast must be > 0, got " + OptionValue(loss_contrast))
             .ok() &&
         solve.Check(error);
}

TemplateTrackState InitialTemplateState(const HeadTemplate& head) {
  TemplateTrackState state;
  state.normalization.template_mean = head.mean;
  state.normalization.image_mean = head.mean;
  state.normalization.v = std::max(1e-9, head.sum_sq);  // eq. 27 with I = I_T: sqrt(sum^2 * sum^2).
  state.outliers.assign(head.size(), false);
  state.points_used_before = head.size();
  return state;
}

TemplateResult RefinePose(const cv::Mat& image, const HeadTemplate& head, const std::vector<Eigen::Vector3d>& points,
                          const TemplateTrackState& state, const Pose& start, const Camera& camera,
                          const TemplateTrackerOptions& options) {
  CHECK_EQ(image.type(), CV_32FC1);
  CHECK_EQ(static_cast<int>(points.size()), head.size());
  CHECK_EQ(static_cast<int>(state.outliers.size()), head.size());
  std::vector<Eigen::Vector3d> used_points;
  std::vector<double> used_intensities;
  std::vector<int> used_index;
  std::vector<double> used_weights;  // The points' weights (ExtractHeadTemplate's; none: every point 1).
  for (int i = 0; i < head.size(); ++i) {
    if (options.remove_outliers && state.outliers[i]) continue;
    used_points.push_back(points[i]);
    used_intensities.push_back(head.intensities[i]);
    if (!head.weights.empty()) used_weights.push_back(head.weights[i]);
    used_index.push_back(i);
  }
  TemplateResult result;
  result.points_used = static_cast<int>(used_points.size());
  const double n_p = std::max(1, result.points_used);
  ZssdNormalization norm = state.normalization;
  if (options.normalization == TemplateTrackerOptions::Normalization::kStartPose) {
    // eq. 27 over this frame at the starting pose and the points used.
    const std::vector<double> at_start =
        SampleAtPoints(image, WithDepthGain(used_points, state.depth_gain), start, camera);
    double mean = 0.0, t_mean = 0.0;
    for (size_t i = 0; i < at_start.size(); ++i) {
      mean += at_start[i];
      t_mean += used_intensities[i];
    }
    mean /= n_p;
    t_mean /= n_p;
    double ss_i = 0.0, ss_t = 0.0;
    for (size_t i = 0; i < at_start.size(); ++i) {
      ss_i += (at_start[i] - mean) * (at_start[i] - mean);
      ss_t += (used_intensities[i] - t_mean) * (used_intensities[i] - t_mean);
    }
    norm.template_mean = t_mean;
    norm.image_mean = mean;
    // The image's contrast brought to the template's: sigma_T / sigma_I.
    norm.image_gain = ss_i > 1e-9 ? std::sqrt(ss_t / ss_i) : 1.0;
    norm.v = std::max(1e-9, std::sqrt(ss_t * ss_i) * norm.image_gain);
  } else {
    // eq. 31, 32: the previous frame's v corrected for the change in the number of points.
    const double c = static_cast<double>(state.points_used_before) * head.size() / (n_p * n_p);
    norm.v = std::sqrt(c) * state.normalization.v;
  }

  result.pose = start;
  double depth_gain = state.depth_gain;
  ceres::Problem problem;
  problem.AddResidualBlock(TemplateCost::Create(image, used_points, used_intensities, norm, camera, used_weights,
                                                TemplateLoss(head, norm, options)),
                           nullptr, result.pose.data(), &depth_gain);
  problem.SetParameterLowerBound(result.pose.data(), Pose::kScale, 1e-3);
  if (options.depth_gain_stddev > 0.0) {
    // A prior that holds the gain near its last value: it moves only where the
    // images demand it. Its spread is stated for 400 points (the thesis's
    // template) and grows with the points used, so that dropping outliers
    // does not shift the balance between data and prior.
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<DepthGainPrior, 1, 1>(new DepthGainPrior(
                                 state.depth_gain, options.depth_gain_stddev * std::sqrt(n_p / 400.0))),
                             nullptr, &depth_gain);
    problem.SetParameterLowerBound(&depth_gain, 0, 0.6);
    problem.SetParameterUpperBound(&depth_gain, 0, 1.6);
  } else {
    problem.SetParameterBlockConstant(&depth_gain);
  }
  result.summary = Solve(options.solve, &problem);

  // The result measured over every template point: ZSSD-N (eq. 26) over the
  // points used, the next frame's normalisation (eq. 27 at the result) and
  // outliers (eq. 33-35).
  const std::vector<double> sampled = SampleAtPoints(image, WithDepthGain(points, depth_gain), result.pose, camera);
  double image_mean = 0.0;
  for (double v : sampled) image_mean += v;
  image_mean /= std::max<size_t>(1, sampled.size());
  double used_t = 0.0, used_i = 0.0;
  for (int i : used_index) {
    used_t += head.intensities[i];
    used_i += sampled[i];
  }
  used_t /= n_p;
  used_i /= n_p;
  double ssd = 0.0, st = 0.0, si = 0.0;
  for (int i : used_index) {
    const double t = head.intensities[i] - used_t, v = sampled[i] - used_i;
    ssd += (t - v) * (t - v);
    st += t * t;
    si += v * v;
  }
  result.zssd = ssd / std::sqrt(std::max(1e-12, st * si));  // eq. 26

  double sum_sq_image = 0.0;
  for (double v : sampled) sum_sq_image += (v - image_mean) * (v - image_mean);
  result.next.normalization.template_mean = head.mean;
  result.next.normalization.image_mean = image_mean;
  result.next.normalization.v = std::max(1e-9, std::sqrt(head.sum_sq * sum_sq_image));  // eq. 27
  result.next.points_used_before = head.size();
  result.next.depth_gain = depth_gain;

  // eq. 34: x_i = e_norm^2 (eq. 30 at the result, with the new normalisation
  // and the contrast correction the solve used).
  std::vector<double> x(head.size());
  const double inv_sqrt_v = 1.0 / std::sqrt(result.next.normalization.v);
  for (int i = 0; i < head.size(); ++i) {
    const double e = ((head.intensities[i] - head.mean) - norm.image_gain * (sampled[i] - image_mean)) * inv_sqrt_v;
    x[i] = e * e;
  }
  std::vector<double> sorted = x;
  std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
  const double median = sorted.empty() ? 0.0 : sorted[sorted.size() / 2];
  double var = 0.0;
  for (double v : x) var += (v - median) * (v - median);
  const double sigma_x = std::sqrt(var / std::max<size_t>(1, x.size()));  // eq. 35
  result.next.outliers.assign(head.size(), false);
  std::vector<int> candidates;
  for (int i = 0; i < head.size(); ++i) {
    if (x[i] > options.outlier_sigma * sigma_x) candidates.push_back(i);  // eq. 33
  }
  // Never drop more than max_outlier_share: keep the best of the candidates.
  const size_t max_out = static_cast<size_t>(options.max_outlier_share * head.size());
  if (candidates.size() > max_out) {
    std::sort(candidates.begin(), candidates.end(), [&](int a, int b) { return x[a] > x[b]; });
    candidates.resize(max_out);
  }
  for (int i : candidates) result.next.outliers[i] = true;
  return result;
}

}  // namespace facetrack
