#include <facetrack/trackers/eyebrow_tracker.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <glog/logging.h>

#include <facetrack/core/option_check.h>
#include <facetrack/solvers/eyebrow_cost.h>
#include <facetrack/solvers/solve.h>

namespace facetrack {
namespace {

// The rectified region spans the eyebrow's corners widened this much.
constexpr double kBrowRegionWidening = 1.3;
// A unit beyond this share of its bound (0.1 of 0.15: past a real raise, 0.05
// to 0.1) has the brow fitted again from neutral (TrackEyebrow).
constexpr double kFarOut = 2.0 / 3.0;

// The share of the columns (the middle 70 % of them) where `row` of the
// rectified image is darker by `contrast` than the rows `gap` above and
// below: how much of it is a thin dark line across the brow.
double LineCoverage(const cv::Mat& rectified, int row, int gap, double contrast) {
  if (row - gap < 0 || row + gap >= rectified.rows) return 0.0;
  const int c0 = rectified.cols * 15 / 100, c1 = rectified.cols - c0;
  int dark = 0;
  for (int c = c0; c < c1; ++c) {
    const float v = rectified.at<float>(row, c);
    dark += std::min(rectified.at<float>(row - gap, c), rectified.at<float>(row + gap, c)) - v >= contrast;
  }
  return static_cast<double>(dark) / (c1 - c0);
}

// The row within [from, to] whose line covers the most columns, and that coverage.
std::pair<int, double> BestLine(const cv::Mat& rectified, int from, int to, int gap, double contrast) {
  std::pair<int, double> best{-1, 0.0};
  for (int row = std::max(0, from); row <= std::min(rectified.rows - 1, to); ++row) {
    const double coverage = LineCoverage(rectified, row, gap, contrast);
    if (coverage > best.second) best = {row, coverage};
  }
  return best;
}

// Glasses: a rim's top bar below the brow (EyebrowModel::rim_row), found at
// initialisation, searched from the row above the brow's corners down to
// two rows above the eye's top (`eye_top_row`), whose lid is a dark line too.
void FindRim(const EyebrowTrackerOptions& options, const cv::Mat& rectified, double eye_top_row, EyebrowModel* brow) {
  if (options.rim_coverage <= 0.0) return;
  const int from = cvRound(std::max(brow->centres[0].y(), brow->centres[2].y())) - 1;
  const int to = cvRound(eye_top_row) - 2;
  const auto [row, coverage] = BestLine(rectified, from, to, options.rim_gap_px, options.rim_contrast);
  if (row < 0 || coverage < options.rim_coverage) return;
  brow->rim_row = row;
}

// The rim painted out of a rectified brow: found again within rim_gap_px
// rows of where it was (the glasses sit in front of the face, so they
// shift against it as the head turns), the rows between rim_gap_px above
// and below it replaced, column by column, by the line between those two.
void PaintOutRim(const EyebrowModel& brow, const EyebrowTrackerOptions& options, cv::Mat* rectified) {
  if (brow.rim_row < 0) return;
  const int gap = options.rim_gap_px;
  int row = BestLine(*rectified, brow.rim_row - gap, brow.rim_row + gap, gap, options.rim_contrast).first;
  if (row < 0) row = brow.rim_row;
  // The rows the line test calls the line: up to 2 gap - 1 thick.
  const int top = row - gap, bottom = row + gap;
  if (top < 0 || bottom >= rectified->rows) return;
  for (int c = 0; c < rectified->cols; ++c) {
    const float a = rectified->at<float>(top, c), b = rectified->at<float>(bottom, c);
    for (int r = top + 1; r < bottom; ++r) {
      rectified->at<float>(r, c) = a + (b - a) * static_cast<float>(r - top) / static_cast<float>(bottom - top);
    }
  }
}

// The templates and the rectified frame carrying the same motion blur
// (TrackEyebrow): the frame's on the templates, the initial frame's on the
// frame.
struct BlurredMatch {
  std::vector<cv::Mat> templates;
  Eigen::Vector2d frame_blur = Eigen::Vector2d::Zero();
};

BlurredMatch MatchBlur(const EyebrowModel& brow, const Eigen::Vector2d& blur) {
  BlurredMatch match{brow.templates, brow.initial_blur.value_or(Eigen::Vector2d::Zero())};
  if (!(blur.norm() >= 0.5 || match.frame_blur.norm() >= 0.5)) return match;
  std::vector<cv::Rect> cut;  // Where each template was cut (MakeEyebrowModel).
  for (size_t i = 0; i < brow.templates.size(); ++i) {
    const cv::Mat& t = brow.templates[i];
    cut.emplace_back(cvRound(brow.centres[i].x() - (t.cols - 1) / 2.0),
                     cvRound(brow.centres[i].y() - (t.rows - 1) / 2.0), t.cols, t.rows);
  }
  const cv::Mat blurred = BlurAlong(brow.initial, blur, cut);
  for (size_t i = 0; i < cut.size(); ++i) match.templates[i] = blurred(cut[i]);
  return match;
}

// One fit of eq. 48 in the brow rectified with `animation` (into
// *rectified), from zero: the parts' displacements in *x, not yet clamped.
SolveSummary FitBrow(const EyebrowModel& brow, const CandideModel& model, const Eigen::VectorXd& identity,
                     const cv::Mat& image, const Pose& pose, const Camera& camera, const BlurredMatch& match,
                     const EyebrowTrackerOptions& options, const Eigen::VectorXd& animation, cv::Mat* rectified,
                     Eigen::Vector3d* x) {
  *rectified = BlurAlong(RenderBrow(brow, model, identity, image, pose, camera, options, animation), match.frame_blur);
  // eq. 48 with TinySolver (docs/solver_benchmark.md: the same result as a
  // Ceres Problem, 2.4 times faster); the step is clamped afterwards.
  const EyebrowCost cost(*rectified, brow.centres, match.templates, options.shape_weight);
  *x = Eigen::Vector3d::Zero();
  return SolveTiny<3>(options.solve, cost, x);
}

// Each part's mean squared residual of that fit at x.
Eigen::Vector3d PartErrors(const EyebrowModel& brow, const cv::Mat& rectified, const BlurredMatch& match,
                           const EyebrowTrackerOptions& options, const Eigen::Vector3d& x) {
  const EyebrowCost cost(rectified, brow.centres, match.templates, options.shape_weight);
  std::vector<double> residuals(cost.num_residuals());
  cost(x.data(), residuals.data());
  const int n = cost.num_residuals() / EyebrowCost::kParts;
  Eigen::Vector3d error;
  for (int i = 0; i < EyebrowCost::kParts; ++i) {
    error[i] = Eigen::Map<const Eigen::VectorXd>(residuals.data() + i * n, n).squaredNorm() / n;
  }
  return error;
}

}  // namespace

bool EyebrowTrackerOptions::Check(std::string* error) const {
  // The corner parts sit this far inside the region's sides (pixel centres
  // at margin - 0.5 and size - margin - 0.5): their templates must fit.
  const double margin = 0.5 * size_px * (1.0 - 1.0 / kBrowRegionWidening);
  return OptionCheck("eyebrow", error)
             .InRange("size_px", size_px, 16, 500)
             .InRange("template_w_px", template_w_px, 3, size_px / 2)
             .InRange("template_h_px", template_h_px, 3, size_px / 2)
             .That((template_w_px - 1) / 2.0 <= margin,
                   "template_w_px " + std::to_string(template_w_px) + " does not fit the corners of a " +
                       std::to_string(size_px) + " px rectified eyebrow: at most " +
                       std::to_string(static_cast<int>(2.0 * margin + 1.0)) + " px")
             .AtLeast("shape_weight", shape_weight, 0.0)
             .Above("max_step_px", max_step_px, 0.0)
             .Above("raise_max", raise_max, raise_min)
             .InRange("outer_inset", outer_inset, 0.0, 0.5)
             .InRange("neutral_recheck", neutral_recheck, 0.0, 1.0)
             .Above("max_yaw_rad", max_yaw_rad, 0.0)
             .InRange("rim_coverage", rim_coverage, 0.0, 1.0)
             .Above("rim_contrast", rim_contrast, 0.0)
             .InRange("rim_gap_px", rim_gap_px, 1, 4)
             .InRange("rim_clearance_px", rim_clearance_px, 0, size_px / 2)
             .ok() &&
         solve.Check(error);
}

EyebrowModel MakeEyebrowModel(const CandideModel& model, const Eigen::Matrix3Xd& shape, bool left, const cv::Mat& image,
                              const Pose& pose, const Camera& camera, const EyebrowTrackerOptions& options) {
  EyebrowModel brow;
  brow.left = left;
  // Outer, middle (top and bottom), inner vertices and the units that raise them.
  const int outer = left ? 15 : 48, mid_top = left ? 16 : 49, mid_bottom = left ? 18 : 51, inner = left ? 17 : 50;
  const char* names[3] = {left ? "raise_l_o_eyebrow" : "raise_r_o_eyebrow",
                          left ? "raise_l_m_eyebrow" : "raise_r_m_eyebrow",
                          left ? "raise_l_i_eyebrow" : "raise_r_i_eyebrow"};
  const int vertices[3] = {outer, mid_top, inner};
  const int eye_top = left ? 21 : 54;  // The upper lid's middle.
  Eigen::Vector2d parts[3] = {shape.col(outer).head<2>(),
                              0.5 * (shape.col(mid_top).head<2>() + shape.col(mid_bottom).head<2>()),
                              shape.col(inner).head<2>()};
  // A square region around the brow, a little wider than it.
  const double x_lo = std::min(parts[0].x(), parts[2].x()), x_hi = std::max(parts[0].x(), parts[2].x());
  const double half = 0.5 * (x_hi - x_lo) * kBrowRegionWidening;
  const Eigen::Vector2d centre(0.5 * (x_lo + x_hi), parts[1].y());
  // A brow thins and fades towards its outer end, where vertex 15 / 48 sits:
  // a template centred there holds half skin, and a model placed a few per
  // cent too large puts it past the brow (docs/decisions.md, "The outer
  // eyebrow part moved inwards"). Its rate stays the vertex's.
  parts[0] += options.outer_inset * (parts[1] - parts[0]);
  brow.region = RectifiedRegion(shape, model.triangles, centre - Eigen::Vector2d(half, half),
                                centre + Eigen::Vector2d(half, half), options.size_px, options.size_px);
  cv::Mat rectified, mask;
  brow.region.Render(image, shape, model.triangles, pose, camera, &rectified, &mask);
  brow.valid = true;
  for (int i = 0; i < 3; ++i) brow.centres.push_back(brow.region.ToPixel(parts[i]));
  FindRim(options, rectified, brow.region.ToPixel(shape.col(eye_top).head<2>()).y(), &brow);
  PaintOutRim(brow, options, &rectified);
  brow.initial = rectified;
  for (int i = 0; i < 3; ++i) {
    cv::Rect r(cvRound(brow.centres[i].x() - (options.template_w_px - 1) / 2.0),
               cvRound(brow.centres[i].y() - (options.template_h_px - 1) / 2.0), options.template_w_px,
               options.template_h_px);
    // Above a rim (EyebrowTrackerOptions::rim_clearance_px): cut higher, the part's centre with it.
    if (brow.rim_row >= 0 && options.rim_clearance_px > 0) {
      r.y = std::max(0, std::min(r.y, brow.rim_row - options.rim_clearance_px - options.template_h_px + 1));
    }
    if ((r & cv::Rect(0, 0, rectified.cols, rectified.rows)) != r) {
      brow.valid = false;
      brow.templates.emplace_back();
      continue;
    }
    // The patch's own centre, so the cost samples exactly the template's pixels at zero displacement.
    brow.centres[i] = Eigen::Vector2d(r.x + (r.width - 1) / 2.0, r.y + (r.height - 1) / 2.0);
    brow.templates.push_back(rectified(r).clone());
    brow.units[i] = model.FindAnimationUnit(names[i]);
    for (const auto& [v, d] : brow.units[i] >= 0 ? model.animation_units[brow.units[i]].displacements
                                                 : std::vector<std::pair<int, Eigen::Vector3d>>()) {
      if (v == vertices[i]) brow.rates[i] = d.y();
    }
    if (brow.units[i] < 0 || brow.rates[i] == 0.0) brow.valid = false;
  }
  return brow;
}

cv::Mat RenderBrow(const EyebrowModel& brow, const CandideModel& model, const Eigen::VectorXd& identity,
                   const cv::Mat& image, const Pose& pose, const Camera& camera, const EyebrowTrackerOptions& options,
                   const Eigen::VectorXd& animation) {
  cv::Mat rectified, mask;
  brow.region.Render(image, model.Deform(identity, animation), model.triangles, pose, camera, &rectified, &mask);
  PaintOutRim(brow, options, &rectified);
  return rectified;
}

Eigen::Vector2d EyebrowBlur(const EyebrowModel& brow, const Eigen::Matrix3Xd& shape, const Pose& from, const Pose& to,
                            const Camera& camera, double shutter) {
  return RegionBlur(brow.region, shape.col(brow.left ? 16 : 49), from, to, camera, shutter);
}

EyebrowResult TrackEyebrow(const EyebrowModel& brow, const CandideModel& model, const Eigen::VectorXd& identity,
                           const cv::Mat& image, const Pose& pose, const Camera& camera, const Eigen::Vector2d& blur,
                           const EyebrowTrackerOptions& options, Eigen::VectorXd* animation) {
  CHECK(brow.valid);
  EyebrowResult result;
  const BlurredMatch match = MatchBlur(brow, blur);
  // The outer part beyond max_yaw_rad on the far side keeps its unit.
  const double outer_before = (*animation)[brow.units[0]];
  const bool outer_seen = brow.left ? pose.ry() <= options.max_yaw_rad : pose.ry() >= -options.max_yaw_rad;
  Eigen::Vector3d x;
  result.summary =
      FitBrow(brow, model, identity, image, pose, camera, match, options, *animation, &result.rectified, &x);
  if (!result.summary.usable) return result;
  const double r = brow.region.step().y();
  // Rows run down, model y up; as eq. 44: alpha += dy_model / rate, the
  // step clamped.
  const auto update = [&](int i, double from, double d) {
    d = std::clamp(d, -options.max_step_px, options.max_step_px);
    return std::clamp(from - d * r / brow.rates[i], options.raise_min, options.raise_max);
  };
  bool far_out = false;
  for (int i = 0; i < 3; ++i) {
    result.displacement_px[i] = std::clamp(x[i], -options.max_step_px, options.max_step_px);
    double& alpha = (*animation)[brow.units[i]];
    alpha = update(i, alpha, x[i]);
    far_out = far_out || alpha <= kFarOut * options.raise_min || alpha >= kFarOut * options.raise_max;
  }
  // Not in the thesis: a unit near its bound has likely lost its brow (a
  // part lifted onto the forehead finds no texture to come back by). The
  // brow is fitted once more from neutral, and a part that matches there
  // with under neutral_recheck of its error takes that fit (docs/decisions.md,
  // "An eyebrow unit near its bound fitted again from neutral").
  if (options.neutral_recheck > 0.0 && far_out) {
    Eigen::VectorXd neutral = *animation;
    for (int unit : brow.units) neutral[unit] = 0.0;
    cv::Mat rectified;
    Eigen::Vector3d x0;
    if (FitBrow(brow, model, identity, image, pose, camera, match, options, neutral, &rectified, &x0).usable) {
      const Eigen::Vector3d error = PartErrors(brow, result.rectified, match, options, x);
      const Eigen::Vector3d error0 = PartErrors(brow, rectified, match, options, x0);
      for (int i = 0; i < 3; ++i) {
        if (error0[i] < options.neutral_recheck * error[i]) (*animation)[brow.units[i]] = update(i, 0.0, x0[i]);
      }
    }
  }
  if (!outer_seen) (*animation)[brow.units[0]] = outer_before;
  return result;
}

}  // namespace facetrack
