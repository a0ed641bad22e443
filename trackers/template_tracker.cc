#include <facetrack/trackers/template_tracker.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <utility>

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

// A normal distribution's standard deviation per median absolute deviation.
constexpr double kMadToSigma = 1.4826;

double Median(std::vector<double> values) {
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

// Zero-mean sums of the template's and the image's intensities over the
// points `which` (indices into both): eq. 26's and eq. 27's terms.
struct ZeroMeanSums {
  double template_mean = 0.0, image_mean = 0.0;
  double ss_t = 0.0, ss_i = 0.0, ssd = 0.0;  // sum (t - mean)^2, sum (i - mean)^2, sum ((t - mean) - (i - mean))^2.
};
ZeroMeanSums SumsOver(const std::vector<double>& t, const std::vector<double>& image, const std::vector<int>& which) {
  ZeroMeanSums z;
  const double n = std::max<size_t>(1, which.size());
  for (int i : which) {
    z.template_mean += t[i];
    z.image_mean += image[i];
  }
  z.template_mean /= n;
  z.image_mean /= n;
  for (int i : which) {
    const double a = t[i] - z.template_mean, b = image[i] - z.image_mean;
    z.ss_t += a * a;
    z.ss_i += b * b;
    z.ssd += (a - b) * (a - b);
  }
  return z;
}

// eq. 26 from the sums: 0 a perfect match, 2 uncorrelated.
double Zssd(const ZeroMeanSums& z) { return z.ssd / std::sqrt(std::max(1e-12, z.ss_t * z.ss_i)); }

// eq. 33-35 on each point's squared residual x: the points above
// outlier_sigma times x's spread about its median, at most
// max_outlier_share of them (the worst).
std::vector<bool> OutlierTest(const std::vector<double>& x, const TemplateTrackerOptions& options) {
  const double median = x.empty() ? 0.0 : Median(x);
  double var = 0.0;
  for (double v : x) var += (v - median) * (v - median);
  const double sigma_x = std::sqrt(var / std::max<size_t>(1, x.size()));  // eq. 35
  std::vector<int> candidates;
  for (size_t i = 0; i < x.size(); ++i) {
    if (x[i] > options.outlier_sigma * sigma_x) candidates.push_back(static_cast<int>(i));  // eq. 33
  }
  const size_t max_out = static_cast<size_t>(options.max_outlier_share * x.size());
  if (candidates.size() > max_out) {
    std::sort(candidates.begin(), candidates.end(), [&](int a, int b) { return x[a] > x[b]; });
    candidates.resize(max_out);
  }
  std::vector<bool> out(x.size(), false);
  for (int i : candidates) out[i] = true;
  return out;
}

// eq. 34's x_i = e_norm^2 of eq. 30 for the points `which` of t and image,
// about the sums' means, the image's contrast scaled by `gain`, over v.
std::vector<double> SquaredResiduals(const std::vector<double>& t, const std::vector<double>& image,
                                     const std::vector<int>& which, const ZeroMeanSums& z, double gain, double v) {
  std::vector<double> x;
  x.reserve(which.size());
  for (int i : which) {
    const double e = (t[i] - z.template_mean) - gain * (image[i] - z.image_mean);
    x.push_back(e * e / v);
  }
  return x;
}

// The points of `which` that match like the face: their residual's size
// |e| within `mads` scaled median absolute deviations of its median. The
// residuals are taken about the means and contrast of the points kept the
// pass before (at first all of them), in up to kFacePasses passes: a bright
// occluder so lowers the contrast of the first pass that the face's points
// match no better than its own. Not eq. 35's spread, which the occluder's
// residuals inflate until most of them pass (docs/robust_fitting.md,
// "Occluders on a low-contrast face").
std::vector<int> FacePoints(const std::vector<double>& t, const std::vector<double>& image,
                            const std::vector<int>& which, double mads) {
  constexpr int kFacePasses = 3;
  std::vector<int> kept = which;
  for (int pass = 0; pass < kFacePasses && !kept.empty(); ++pass) {
    const ZeroMeanSums z = SumsOver(t, image, kept);
    const double gain = z.ss_i > 1e-9 ? std::sqrt(z.ss_t / z.ss_i) : 1.0;
    std::vector<double> size = SquaredResiduals(t, image, which, z, gain, 1.0);
    for (double& e : size) e = std::sqrt(e);
    const double median = Median(size);
    std::vector<double> deviation = size;
    for (double& d : deviation) d = std::abs(d - median);
    const double limit = median + mads * kMadToSigma * Median(deviation);
    std::vector<int> next;
    for (size_t k = 0; k < which.size(); ++k) {
      if (size[k] <= limit) next.push_back(which[k]);
    }
    if (next == kept) break;  // The same points again: so would every further pass be.
    kept = std::move(next);
  }
  return kept.empty() ? which : kept;
}

}  // namespace

bool TemplateTrackerOptions::Check(std::string* error) const {
  return grid.Check(error) &&
         OptionCheck("template", error)
             .Above("outlier_sigma", outlier_sigma, 0.0)
             .AtLeast("depth_gain_stddev", depth_gain_stddev, 0.0)
             .InRange("max_outlier_share", max_outlier_share, 0.0, 0.9)
             .AtLeast("face_mads", face_mads, 0.0)
             .AtLeast("normalization_mads", normalization_mads, 0.0)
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
    // eq. 27 over this frame at the starting pose and the points used (the
    // face's among them, with normalization_mads).
    const std::vector<double> at_start =
        SampleAtPoints(image, WithDepthGain(used_points, state.depth_gain), start, camera);
    std::vector<int> measured(at_start.size());
    std::iota(measured.begin(), measured.end(), 0);
    if (options.normalization_mads > 0.0) {
      measured = FacePoints(used_intensities, at_start, measured, options.normalization_mads);
    }
    const ZeroMeanSums z = SumsOver(used_intensities, at_start, measured);
    norm.template_mean = z.template_mean;
    norm.image_mean = z.image_mean;
    // The image's contrast brought to the template's: sigma_T / sigma_I.
    norm.image_gain = z.ss_i > 1e-9 ? std::sqrt(z.ss_t / z.ss_i) : 1.0;
    norm.v = std::max(1e-9, std::sqrt(z.ss_t * z.ss_i) * norm.image_gain);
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
  result.zssd = Zssd(SumsOver(head.intensities, sampled, used_index));  // eq. 26

  std::vector<int> every(head.size());
  std::iota(every.begin(), every.end(), 0);
  const ZeroMeanSums over_all = SumsOver(head.intensities, sampled, every);
  result.next.normalization.template_mean = head.mean;
  result.next.normalization.image_mean = over_all.image_mean;
  result.next.normalization.v = std::max(1e-9, std::sqrt(head.sum_sq * over_all.ss_i));  // eq. 27
  result.next.points_used_before = head.size();
  result.next.depth_gain = depth_gain;

  // eq. 34: x_i = e_norm^2 (eq. 30 at the result, with the new normalisation
  // and the contrast correction the solve used).
  ZeroMeanSums about;
  about.template_mean = head.mean;
  about.image_mean = over_all.image_mean;
  const std::vector<double> x =
      SquaredResiduals(head.intensities, sampled, every, about, norm.image_gain, result.next.normalization.v);
  result.next.outliers = OutlierTest(x, options);
  return result;
}

double FaceZssd(const cv::Mat& image, const HeadTemplate& head, const std::vector<Eigen::Vector3d>& points,
                const TemplateTrackState& state, const TemplateResult& result, const Camera& camera,
                const TemplateTrackerOptions& options) {
  if (options.face_mads <= 0.0) return result.zssd;
  std::vector<int> used;
  for (int i = 0; i < head.size(); ++i) {
    if (!(options.remove_outliers && state.outliers[i])) used.push_back(i);
  }
  const std::vector<double> sampled =
      SampleAtPoints(image, WithDepthGain(points, result.next.depth_gain), result.pose, camera);
  return Zssd(SumsOver(head.intensities, sampled, FacePoints(head.intensities, sampled, used, options.face_mads)));
}

PartMatch MatchOver(const cv::Mat& image, const HeadTemplate& head, const Eigen::Matrix3Xd& shape,
                    const std::vector<Eigen::Vector3i>& triangles, const std::vector<int>& which, const Pose& pose,
                    double depth_gain, const Camera& camera) {
  PartMatch match;
  if (which.empty()) return match;
  std::vector<Eigen::Vector3d> chosen;
  std::vector<double> intensities;
  for (int i : which) {
    chosen.push_back(head.points[i].On(shape, triangles));
    intensities.push_back(head.intensities[i]);
  }
  const std::vector<double> sampled = SampleAtPoints(image, WithDepthGain(chosen, depth_gain), pose, camera);
  std::vector<int> all(which.size());
  for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<int>(k);
  const ZeroMeanSums z = SumsOver(intensities, sampled, all);
  match.zssd = Zssd(z);
  // A black frame (a fade, a covered lens) is no change of light: no gain.
  if (z.template_mean > 1.0 && z.image_mean > 1.0) match.gain = z.image_mean / z.template_mean;
  return match;
}

}  // namespace facetrack
