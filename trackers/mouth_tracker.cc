#include <facetrack/trackers/mouth_tracker.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/LU>
#include <glog/logging.h>
#include <opencv2/imgproc.hpp>

#include <facetrack/core/option_check.h>

namespace facetrack {
namespace {

// The rectified mouth spans the corners' distance widened this much.
constexpr double kMouthRegionWidening = 1.45;

double UnitRate(const CandideModel& model, int unit, int vertex, int axis) {
  if (unit < 0) return 0.0;
  for (const auto& [v, d] : model.animation_units[unit].displacements) {
    if (v == vertex) return d[axis];
  }
  return 0.0;
}

// The patch of `image` centred (rounded) on `centre`, clipped to the image; empty when it does not fit.
cv::Rect PatchAt(const Eigen::Vector2d& centre, int w, int h, const cv::Mat& image) {
  const cv::Rect r(cvRound(centre.x() - w / 2.0), cvRound(centre.y() - h / 2.0), w, h);
  return (r & cv::Rect(0, 0, image.cols, image.rows)) == r ? r : cv::Rect();
}

double ClampUnit(double v, double lo, double hi) { return std::clamp(v, lo, hi); }

// Sub-pixel offset of a minimum from three samples (a parabola), in [-0.5, 0.5].
double Parabola(double left, double centre, double right) {
  const double denom = left - 2.0 * centre + right;
  if (!(denom > 1e-12)) return 0.0;
  return std::clamp(0.5 * (left - right) / denom, -0.5, 0.5);
}

// The point (x, y) of the model's frontal view, at depth z, that `pose`
// projects onto `image_point`: Newton's steps from `start`, with
// finite-difference derivatives. `start` where they fail.
Eigen::Vector2d FrontalPointAt(const Eigen::Vector2d& image_point, double z, const Eigen::Vector2d& start,
                               const Pose& pose, const Camera& camera) {
  const PoseCamera<double> view(pose.data(), camera);
  const auto project = [&](const Eigen::Vector2d& xy) { return view.Project(Eigen::Vector3d(xy.x(), xy.y(), z)); };
  constexpr double kStep = 1e-4;  // Model units.
  Eigen::Vector2d xy = start;
  for (int i = 0; i < 5; ++i) {
    const Eigen::Vector2d at = project(xy);
    Eigen::Matrix2d jacobian;
    jacobian.col(0) = (project(xy + Eigen::Vector2d(kStep, 0.0)) - at) / kStep;
    jacobian.col(1) = (project(xy + Eigen::Vector2d(0.0, kStep)) - at) / kStep;
    if (!(std::abs(jacobian.determinant()) > 1e-12)) return start;
    xy += jacobian.inverse() * (image_point - at);
  }
  return xy.allFinite() ? xy : start;
}

// The corners' origins moved onto the landmarks' mouth corners (iBUG 54 is
// the subject's left, vertex 31; 48 the right, vertex 64), each where it
// lies within corner_search_px of the model's corner and its template fits
// in the rectified image. True for each moved.
void CornersOnLandmarks(const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector2d>& landmarks, const Pose& pose,
                        const Camera& camera, const MouthTrackerOptions& options, const cv::Mat& rectified,
                        MouthModel* mouth, bool moved[MouthModel::kNumParts]) {
  const struct {
    int part, vertex, landmark;
  } corners[] = {{MouthModel::kLeftCorner, 31, 54}, {MouthModel::kRightCorner, 64, 48}};
  for (const auto& c : corners) {
    const Eigen::Vector2d model_xy = shape.col(c.vertex).head<2>();
    const Eigen::Vector2d seen =
        mouth->region.ToPixel(FrontalPointAt(landmarks[c.landmark], shape(2, c.vertex), model_xy, pose, camera));
    const Eigen::Vector2d off = seen - mouth->origins[c.part];
    const int size = options.corner_template_px;
    if (off.cwiseAbs().maxCoeff() > options.corner_search_px || PatchAt(seen, size, size, rectified).empty()) continue;
    mouth->origins[c.part] = seen;
    moved[c.part] = true;
  }
}

}  // namespace

bool MouthTrackerOptions::Check(std::string* error) const {
  // The corners' centres sit this far inside the region's sides, and the
  // Harris refinement may move them harris_window_px further out: their
  // templates must still be cut there.
  const double margin = 0.5 * width_px * (1.0 - 1.0 / kMouthRegionWidening) - harris_window_px;
  return OptionCheck("mouth", error)
      .InRange("width_px", width_px, 40, 1000)
      .InRange("height_px", height_px, 24, 1000)
      .AtLeast("lip_template_w_px", lip_template_w_px, 6)
      .AtLeast("lip_template_h_px", lip_template_h_px, 4)
      .AtLeast("corner_template_px", corner_template_px, 5)
      .AtLeast("lip_search_px", lip_search_px, 1)
      .AtLeast("upper_lip_search_px", upper_lip_search_px, 1)
      .AtLeast("corner_search_px", corner_search_px, 1)
      .AtLeast("harris_window_px", harris_window_px, 0)
      .InRange("iterations", iterations, 1, 10)
      // The lips meet about half-way down the region: each lip template,
      // with its gap to that line, must fit in its half.
      .That(lip_template_gap_px >= 0 && lip_template_gap_px + lip_template_h_px <= height_px / 2,
            "lip_template_gap_px " + std::to_string(lip_template_gap_px) + " with lip_template_h_px " +
                std::to_string(lip_template_h_px) + " does not fit half of a " + std::to_string(height_px) +
                " px high rectified mouth (gap >= 0, gap + height <= " + std::to_string(height_px / 2) + ")")
      .Above("max_yaw_rad", max_yaw_rad, 0.0)
      .AtLeast("hold_ratio", hold_ratio, 0.0)
      .AtLeast("hold_floor", hold_floor, 0.0)
      .InRange("hold_history", hold_history, 1, 100000)
      .AtLeast("cover_ratio", cover_ratio, 0.0)
      .AtLeast("cover_floor", cover_floor, 0.0)
      .AtLeast("surround_margin", surround_margin, 0.0)
      .Above("cover_error_floor", cover_error_floor, 0.0)
      .InRange("cover_history", cover_history, 1, 100000)
      .InRange("cover_lookback", cover_lookback, 1, 1000)
      .InRange("cover_warmup", cover_warmup, 1, cover_history)
      .That(corner_template_px / 2.0 <= margin && corner_template_px / 2.0 <= height_px / 2.0 - harris_window_px,
            "corner_template_px " + std::to_string(corner_template_px) + " does not fit the corners of a " +
                std::to_string(width_px) + " x " + std::to_string(height_px) +
                " px rectified mouth with harris_window_px " + std::to_string(harris_window_px))
      .ok();
}

double MouthSimilarity(const cv::Mat& templ, const cv::Mat& image, int x, int y, double area_sum_sq, int area_count) {
  const int n = templ.rows * templ.cols;
  double t_mean = 0.0, i_mean = 0.0;
  for (int r = 0; r < templ.rows; ++r) {
    for (int c = 0; c < templ.cols; ++c) {
      t_mean += templ.at<float>(r, c);
      i_mean += image.at<float>(y + r, x + c);
    }
  }
  t_mean /= n;
  i_mean /= n;
  double ssd = 0.0, t_sq = 0.0;
  for (int r = 0; r < templ.rows; ++r) {
    for (int c = 0; c < templ.cols; ++c) {
      const double t = templ.at<float>(r, c) - t_mean;
      const double d = t - (image.at<float>(y + r, x + c) - i_mean);
      ssd += d * d;
      t_sq += t * t;
    }
  }
  const double c = static_cast<double>(n) * n / (static_cast<double>(area_count) * area_count);  // eq. 43
  return ssd / std::sqrt(std::max(1e-12, c * t_sq * area_sum_sq));                               // eq. 42
}

cv::Mat MouthSimilarityMap(const cv::Mat& templ, const cv::Mat& image, const cv::Rect& corners, double area_sum_sq,
                           int area_count) {
  CHECK_EQ(templ.type(), CV_32FC1);
  CHECK_EQ(image.type(), CV_32FC1);
  const int n = templ.rows * templ.cols;
  const cv::Rect windows(corners.x, corners.y, corners.width + templ.cols - 1, corners.height + templ.rows - 1);
  CHECK((windows & cv::Rect(0, 0, image.cols, image.rows)) == windows) << "search windows outside the image";
  // The zero-mean template and its sum of squares.
  const double t_mean = cv::mean(templ)[0];
  cv::Mat t_zero;
  templ.convertTo(t_zero, CV_32F, 1.0, -t_mean);
  const double t_sq = t_zero.dot(t_zero);
  // sum t' I per window (corners.height x corners.width), directly: for
  // these small maps a plain loop costs a fifth of cv::matchTemplate.
  cv::Mat correlation(corners.height, corners.width, CV_64FC1);
  for (int j = 0; j < corners.height; ++j) {
    for (int i = 0; i < corners.width; ++i) {
      double sum_ti = 0.0;
      for (int r = 0; r < templ.rows; ++r) {
        const float* t = t_zero.ptr<float>(r);
        const float* im = image.ptr<float>(corners.y + j + r) + corners.x + i;
        float row = 0.0f;
        for (int c = 0; c < templ.cols; ++c) row += t[c] * im[c];
        sum_ti += row;
      }
      correlation.at<double>(j, i) = sum_ti;
    }
  }
  cv::Mat sum, sq_sum;
  cv::integral(image(windows), sum, sq_sum, CV_64F, CV_64F);
  const double c = static_cast<double>(n) * n / (static_cast<double>(area_count) * area_count);  // eq. 43
  const double denominator = std::sqrt(std::max(1e-12, c * t_sq * area_sum_sq));
  cv::Mat map(corners.height, corners.width, CV_64FC1);
  for (int j = 0; j < corners.height; ++j) {
    for (int i = 0; i < corners.width; ++i) {
      const int i1 = i + templ.cols, j1 = j + templ.rows;
      const double s = sum.at<double>(j1, i1) - sum.at<double>(j, i1) - sum.at<double>(j1, i) + sum.at<double>(j, i);
      const double s2 =
          sq_sum.at<double>(j1, i1) - sq_sum.at<double>(j, i1) - sq_sum.at<double>(j1, i) + sq_sum.at<double>(j, i);
      const double ssd = std::max(0.0, t_sq - 2.0 * correlation.at<double>(j, i) + s2 - s * s / n);
      map.at<double>(j, i) = ssd / denominator;  // eq. 42
    }
  }
  return map;
}

MouthModel MakeMouthModel(const CandideModel& model, const Eigen::Matrix3Xd& shape, const cv::Mat& image,
                          const Pose& pose, const Camera& camera, const MouthTrackerOptions& options,
                          const std::vector<Eigen::Vector2d>& landmarks) {
  MouthModel mouth;
  // The region: the mouth corners' span widened 1.45 times, centred on the lip line.
  const Eigen::Vector2d left = shape.col(31).head<2>(), right = shape.col(64).head<2>();
  const Eigen::Vector2d centre = 0.5 * (left + right);
  const double half_w = kMouthRegionWidening * 0.5 * (left - right).norm();
  const double half_h = half_w * options.height_px / options.width_px;
  mouth.region = RectifiedRegion(shape, model.triangles, centre - Eigen::Vector2d(half_w, half_h),
                                 centre + Eigen::Vector2d(half_w, half_h), options.width_px, options.height_px);
  cv::Mat rectified, mask;
  mouth.region.Render(image, shape, model.triangles, pose, camera, &rectified, &mask);  // Algorithm 1, step 1.
  mouth.initial = rectified;

  // Step 2: the parts' locations, projected from the model; the corners
  // moved onto the landmarks' where the placement has them, else refined
  // with Harris.
  // The lip templates lie on either side of the line where the lips meet
  // (vertices 87 above, 40 below), lip_template_gap_px away from it: the
  // upper one above, the lower one below. The gap keeps the mouth's dark
  // inside, which shows there as the lips part, out of both templates
  // (docs/feature_tracking.md).
  const double half_lip = options.lip_template_h_px / 2.0 + options.lip_template_gap_px;
  mouth.origins[MouthModel::kUpperLip] = mouth.region.ToPixel(shape.col(87).head<2>()) - Eigen::Vector2d(0, half_lip);
  mouth.origins[MouthModel::kLowerLip] = mouth.region.ToPixel(shape.col(40).head<2>()) + Eigen::Vector2d(0, half_lip);
  mouth.origins[MouthModel::kLeftCorner] = mouth.region.ToPixel(left);
  mouth.origins[MouthModel::kRightCorner] = mouth.region.ToPixel(right);
  bool on_landmarks[MouthModel::kNumParts] = {false, false, false, false};
  if (options.landmark_corners && landmarks.size() == 68) {
    CornersOnLandmarks(shape, landmarks, pose, camera, options, rectified, &mouth, on_landmarks);
  }
  if (options.harris_window_px > 0) {
    cv::Mat harris;
    cv::cornerHarris(rectified, harris, 3, 3, 0.04);
    for (int part : {MouthModel::kLeftCorner, MouthModel::kRightCorner}) {
      if (on_landmarks[part]) continue;
      const Eigen::Vector2d o = mouth.origins[part];
      double best = -1e300;
      Eigen::Vector2d best_at = o;
      for (int dy = -options.harris_window_px; dy <= options.harris_window_px; ++dy) {
        for (int dx = -options.harris_window_px; dx <= options.harris_window_px; ++dx) {
          const int x = cvRound(o.x()) + dx, y = cvRound(o.y()) + dy;
          if (x < 0 || y < 0 || x >= harris.cols || y >= harris.rows) continue;
          if (harris.at<float>(y, x) > best) {
            best = harris.at<float>(y, x);
            best_at = Eigen::Vector2d(x, y);
          }
        }
      }
      mouth.origins[part] = best_at;
    }
  }
  // Step 3: the templates.
  const int sizes[MouthModel::kNumParts][2] = {{options.lip_template_w_px, options.lip_template_h_px},
                                               {options.lip_template_w_px, options.lip_template_h_px},
                                               {options.corner_template_px, options.corner_template_px},
                                               {options.corner_template_px, options.corner_template_px}};
  mouth.valid = true;
  for (int part = 0; part < MouthModel::kNumParts; ++part) {
    const cv::Rect r = PatchAt(mouth.origins[part], sizes[part][0], sizes[part][1], rectified);
    if (r.empty()) {
      mouth.valid = false;
      continue;
    }
    mouth.templates[part] = rectified(r).clone();
    mouth.origins[part] = Eigen::Vector2d(r.x + r.width / 2.0, r.y + r.height / 2.0);  // The patch's own centre.
  }
  mouth.au_upper = model.FindAnimationUnit("upper_lip_raiser");
  mouth.au_jaw = model.FindAnimationUnit("jaw_drop");
  mouth.au_stretch = model.FindAnimationUnit("lip_stretcher");
  mouth.au_depress = model.FindAnimationUnit("lip_corner_depressor");
  mouth.rate_upper = UnitRate(model, mouth.au_upper, 87, 1);
  mouth.rate_jaw = UnitRate(model, mouth.au_jaw, 40, 1);
  mouth.rate_stretch_left = UnitRate(model, mouth.au_stretch, 31, 0);
  mouth.rate_stretch_right = UnitRate(model, mouth.au_stretch, 64, 0);
  mouth.rate_depress = UnitRate(model, mouth.au_depress, 31, 1);
  mouth.valid = mouth.valid && mouth.au_upper >= 0 && mouth.au_jaw >= 0 && mouth.au_stretch >= 0 &&
                mouth.au_depress >= 0 && mouth.rate_upper != 0 && mouth.rate_jaw != 0 && mouth.rate_stretch_left != 0 &&
                mouth.rate_stretch_right != 0 && mouth.rate_depress != 0;
  return mouth;
}

namespace {

// How far a part is searched: +- sx, sy rectified pixels (the lips vertically only).
void SearchRange(int part, const MouthTrackerOptions& options, int* sx, int* sy) {
  const bool lip = part == MouthModel::kUpperLip || part == MouthModel::kLowerLip;
  *sx = lip ? 0 : options.corner_search_px;
  *sy = part == MouthModel::kUpperLip ? options.upper_lip_search_px
        : lip                         ? options.lip_search_px
                                      : options.corner_search_px;
}

// The search area A of eq. 42: every window the part's template can take,
// clipped to the rectified image.
cv::Rect SearchArea(const MouthModel& mouth, int part, const MouthTrackerOptions& options) {
  const cv::Mat& templ = mouth.templates[part];  // Only its size: a blurred copy has the same.
  int sx, sy;
  SearchRange(part, options, &sx, &sy);
  const int x0 = cvRound(mouth.origins[part].x() - templ.cols / 2.0);
  const int y0 = cvRound(mouth.origins[part].y() - templ.rows / 2.0);
  return cv::Rect(x0 - sx, y0 - sy, templ.cols + 2 * sx, templ.rows + 2 * sy) &
         cv::Rect(0, 0, mouth.region.cols(), mouth.region.rows());
}

// Step 4b for one part: the similarity map of eq. 42, 43 over its search
// range in `rectified`, its minimum refined to a sub-pixel by a parabola
// along each searched axis. `templ` is the part's template as this frame
// matches it. Returns do - o in rectified pixels; *similarity is eq. 42 at
// the best match.
Eigen::Vector2d MatchPart(const MouthModel& mouth, int part, const cv::Mat& templ, const cv::Mat& rectified,
                          const MouthTrackerOptions& options, double* similarity) {
  int sx, sy;
  SearchRange(part, options, &sx, &sy);
  const int x0 = cvRound(mouth.origins[part].x() - templ.cols / 2.0);
  const int y0 = cvRound(mouth.origins[part].y() - templ.rows / 2.0);
  // The search area A of eq. 42 (clipped to the image) and its spread.
  const cv::Rect area = SearchArea(mouth, part, options);
  cv::Scalar mean, stddev;
  cv::meanStdDev(rectified(area), mean, stddev);
  const double area_sum_sq = stddev[0] * stddev[0] * area.area();
  // The map over the corners that keep the window in the image, and its minimum.
  const int nx = 2 * sx + 1, ny = 2 * sy + 1;
  std::vector<double> map(static_cast<size_t>(nx) * ny, 1e300);
  double best = 1e300;
  int bi = sx, bj = sy;
  const cv::Rect corners = cv::Rect(x0 - sx, y0 - sy, nx, ny) &
                           cv::Rect(0, 0, rectified.cols - templ.cols + 1, rectified.rows - templ.rows + 1);
  if (!corners.empty()) {
    const cv::Mat values = MouthSimilarityMap(templ, rectified, corners, area_sum_sq, area.area());
    for (int r = 0; r < corners.height; ++r) {
      for (int c = 0; c < corners.width; ++c) {
        const int i = corners.x + c - (x0 - sx), j = corners.y + r - (y0 - sy);
        const double v = values.at<double>(r, c);
        map[static_cast<size_t>(j) * nx + i] = v;
        if (v < best) {
          best = v;
          bi = i;
          bj = j;
        }
      }
    }
  }
  *similarity = best;
  double fx = 0.0, fy = 0.0;
  if (bi > 0 && bi + 1 < nx) fx = Parabola(map[bj * nx + bi - 1], map[bj * nx + bi], map[bj * nx + bi + 1]);
  if (bj > 0 && bj + 1 < ny) fy = Parabola(map[(bj - 1) * nx + bi], map[bj * nx + bi], map[(bj + 1) * nx + bi]);
  return Eigen::Vector2d(bi - sx + fx, bj - sy + fy);
}

// The templates as this frame matches them: cut from the initial rectified
// image blurred by the frame's blur.
void BlurredTemplates(const MouthModel& mouth, const Eigen::Vector2d& blur, cv::Mat templates[MouthModel::kNumParts]) {
  std::vector<cv::Rect> cut;  // Where each template was cut (MakeMouthModel).
  for (int part = 0; part < MouthModel::kNumParts; ++part) {
    const cv::Mat& t = mouth.templates[part];
    cut.push_back(PatchAt(mouth.origins[part], t.cols, t.rows, mouth.initial));
  }
  const cv::Mat blurred = BlurAlong(mouth.initial, blur, cut);
  for (int part = 0; part < MouthModel::kNumParts; ++part) templates[part] = blurred(cut[part]);
}

}  // namespace

Eigen::Vector2d MouthBlur(const MouthModel& mouth, const Eigen::Matrix3Xd& shape, const Pose& from, const Pose& to,
                          const Camera& camera, double shutter) {
  // The image's motion at the mouth's centre, between the corners.
  return RegionBlur(mouth.region, 0.5 * (shape.col(31) + shape.col(64)), from, to, camera, shutter);
}

void MouthMatchHistory::Add(const double similarity[MouthModel::kNumParts], const MouthTrackerOptions& options) {
  for (int part = 0; part < MouthModel::kNumParts; ++part) {
    std::deque<double>& recent = recent_[part];
    recent.push_back(similarity[part]);
    while (static_cast<int>(recent.size()) > options.hold_history) recent.pop_front();
    if (options.hold_ratio <= 0.0) continue;
    sorted_.assign(recent.begin(), recent.end());
    std::nth_element(sorted_.begin(), sorted_.begin() + sorted_.size() / 2, sorted_.end());
    hold_above_[part] = std::max(options.hold_floor, options.hold_ratio * sorted_[sorted_.size() / 2]);
  }
}

std::vector<int> MouthSurround(const MouthModel& mouth, const HeadTemplate& head, const Eigen::Matrix3Xd& shape,
                               const std::vector<Eigen::Vector3i>& triangles, const std::vector<bool>& moved,
                               double margin) {
  const Eigen::Vector2d a = mouth.region.ToModel(Eigen::Vector2d::Zero());
  const Eigen::Vector2d b = mouth.region.ToModel(Eigen::Vector2d(mouth.region.cols(), mouth.region.rows()));
  const Eigen::Vector2d size = (a - b).cwiseAbs();
  const Eigen::Vector2d lo = a.cwiseMin(b) - margin * size, hi = a.cwiseMax(b) + margin * size;
  std::vector<int> surround;
  for (int i = 0; i < head.size(); ++i) {
    const Eigen::Vector3i& t = triangles[head.points[i].triangle];
    if (moved[t[0]] || moved[t[1]] || moved[t[2]]) continue;
    const Eigen::Vector2d xy = head.points[i].On(shape, triangles).head<2>();
    if ((xy.array() >= lo.array()).all() && (xy.array() <= hi.array()).all()) surround.push_back(i);
  }
  return surround;
}

void MouthMatchHistory::AddCover(double cover, const MouthTrackerOptions& options) {
  recent_cover_.push_back(cover);
  while (static_cast<int>(recent_cover_.size()) > options.cover_history) recent_cover_.pop_front();
  // Not before a second of frames: the template, just cut, matches the
  // frames after it better than the footage will.
  if (options.cover_ratio <= 0.0 || static_cast<int>(recent_cover_.size()) < options.cover_warmup) return;
  sorted_.assign(recent_cover_.begin(), recent_cover_.end());
  std::nth_element(sorted_.begin(), sorted_.begin() + sorted_.size() / 2, sorted_.end());
  cover_above_ = options.cover_ratio * sorted_[sorted_.size() / 2];
}

MouthResult TrackMouth(const MouthModel& mouth, const CandideModel& model, const Eigen::VectorXd& identity,
                       const cv::Mat& image, const Pose& pose, const Camera& camera, const Eigen::Vector2d& blur,
                       double gain, const MouthTrackerOptions& options, Eigen::VectorXd* animation,
                       MouthMatchHistory* history) {
  CHECK(mouth.valid);
  CHECK_GT(gain, 0.0);
  MouthResult result;
  Eigen::VectorXd& alpha = *animation;
  // The units before this frame, for a part taken for hidden.
  const double before_upper = alpha[mouth.au_upper], before_jaw = alpha[mouth.au_jaw];
  const double before_stretch = alpha[mouth.au_stretch], before_depress = alpha[mouth.au_depress];
  // The search areas of the four parts (eq. 42's A), the only pixels the
  // matching reads: only they are rendered.
  std::vector<cv::Rect> windows;
  for (int part = 0; part < MouthModel::kNumParts; ++part) windows.push_back(SearchArea(mouth, part, options));
  // Not in the thesis: the same blur on both sides of the match, the
  // frame's on the templates and the initial frame's on the frame (a box
  // filter along a line commutes with another). The frame is rendered
  // that much beyond the search areas for its blur.
  const Eigen::Vector2d initial_blur = mouth.initial_blur.value_or(Eigen::Vector2d::Zero());
  const cv::Mat* templates = mouth.templates;
  cv::Mat blurred_templates[MouthModel::kNumParts];
  if (blur.norm() >= 0.5 || initial_blur.norm() >= 0.5) {
    BlurredTemplates(mouth, blur, blurred_templates);
    templates = blurred_templates;
  }
  // The templates in this frame's light (MouthTrackerOptions::follow_light):
  // eq. 42 takes out their means, so a gain on the whole patch is enough.
  cv::Mat lit_templates[MouthModel::kNumParts];
  if (options.follow_light && std::abs(gain - 1.0) > 1e-6) {
    for (int part = 0; part < MouthModel::kNumParts; ++part) lit_templates[part] = templates[part] * gain;
    templates = lit_templates;
  }
  const int reach_x = static_cast<int>(std::ceil(0.5 * std::abs(initial_blur.x()))) + 1;
  const int reach_y = static_cast<int>(std::ceil(0.5 * std::abs(initial_blur.y()))) + 1;
  std::vector<cv::Rect> rendered;
  for (const cv::Rect& w : windows) {
    rendered.push_back(w + cv::Point(-reach_x, -reach_y) + cv::Size(2 * reach_x, 2 * reach_y));
  }
  // The rectified image with `units`, of the parts' search areas only.
  const auto render = [&](const Eigen::VectorXd& units, std::initializer_list<int> parts, cv::Mat* rectified) {
    std::vector<cv::Rect> cells, areas;
    for (int part : parts) {
      cells.push_back(rendered[part]);
      areas.push_back(windows[part]);
    }
    cv::Mat mask;
    mouth.region.Render(image, model.Deform(identity, units), model.triangles, pose, camera, rectified, &mask, cells);
    *rectified = BlurAlong(*rectified, initial_blur, areas);
  };
  // eq. 44's model units per rectified pixel (rows run down, model y up).
  const Eigen::Vector2d r = mouth.region.step();
  const auto model_dy = [&](const Eigen::Vector2d& d) { return -d.y() * r.y(); };
  // Step 4c: beyond the yaw threshold the hidden corner copies the visible
  // one (ry > 0 turns the nose to the image right: the subject's right
  // corner, image left, stays in view).
  const bool left_seen = pose.ry() <= options.max_yaw_rad, right_seen = pose.ry() >= -options.max_yaw_rad;
  const auto follow_yaw = [&](Eigen::Vector2d* d) {
    if (!left_seen) d[MouthModel::kLeftCorner] = d[MouthModel::kRightCorner].cwiseProduct(Eigen::Vector2d(-1.0, 1.0));
    if (!right_seen) d[MouthModel::kRightCorner] = d[MouthModel::kLeftCorner].cwiseProduct(Eigen::Vector2d(-1.0, 1.0));
  };
  // eq. 44 for the corners: the stretcher's and the depressor's steps for
  // the corners' displacements d.
  const auto corner_steps = [&](const Eigen::Vector2d* d, double* stretch, double* depress) {
    *stretch = 0.5 * (d[MouthModel::kLeftCorner].x() * r.x() / mouth.rate_stretch_left +
                      d[MouthModel::kRightCorner].x() * r.x() / mouth.rate_stretch_right);
    *depress =
        0.5 * (model_dy(d[MouthModel::kLeftCorner]) + model_dy(d[MouthModel::kRightCorner])) / mouth.rate_depress;
  };
  for (int round = 0; round < options.iterations; ++round) {
    render(alpha, {MouthModel::kUpperLip, MouthModel::kLowerLip, MouthModel::kLeftCorner, MouthModel::kRightCorner},
           &result.rectified);                 // Step 4a.
    for (int part = 0; part < MouthModel::kNumParts; ++part) {  // Step 4b.
      result.displacement[part] =
          MatchPart(mouth, part, templates[part], result.rectified, options, &result.similarity[part]);
    }
    follow_yaw(result.displacement);  // Step 4c.
    // Step 4d, eq. 44: alpha_i += (do_j - o_j) r s_i, with r the model units
    // per rectified pixel and s_i = 1 / rate.
    const Eigen::Vector2d* d = result.displacement;
    alpha[mouth.au_upper] = ClampUnit(alpha[mouth.au_upper] + model_dy(d[MouthModel::kUpperLip]) / mouth.rate_upper,
                                      options.upper_lip_raiser_min, options.upper_lip_raiser_max);
    alpha[mouth.au_jaw] = ClampUnit(alpha[mouth.au_jaw] + model_dy(d[MouthModel::kLowerLip]) / mouth.rate_jaw,
                                    options.jaw_drop_min, options.jaw_drop_max);
    double stretch, depress;
    corner_steps(d, &stretch, &depress);
    alpha[mouth.au_stretch] =
        ClampUnit(alpha[mouth.au_stretch] + stretch, options.lip_stretcher_min, options.lip_stretcher_max);
    alpha[mouth.au_depress] = ClampUnit(alpha[mouth.au_depress] + depress, options.lip_corner_depressor_min,
                                        options.lip_corner_depressor_max);
  }
  // Not in the thesis: a lip estimated too far open can lose its lip for
  // good. The rectified image samples the model's surface, and the gap
  // between the parted model lips is none of it, so a lip that closes while
  // its unit stays open lies in no rectified pixel. Both lips are searched
  // again from the closed mouth, and a lip that matches better there takes
  // that estimate (docs/decisions.md, "The mouth searched again from closed
  // lips").
  if (options.recheck_closed && (alpha[mouth.au_upper] != 0.0 || alpha[mouth.au_jaw] != 0.0)) {
    Eigen::VectorXd closed = alpha;
    closed[mouth.au_upper] = closed[mouth.au_jaw] = 0.0;
    cv::Mat rectified;
    render(closed, {MouthModel::kUpperLip, MouthModel::kLowerLip}, &rectified);  // The lips only.
    const struct {
      int part, unit;
      double rate, lo, hi;
    } lips[] = {{MouthModel::kUpperLip, mouth.au_upper, mouth.rate_upper, options.upper_lip_raiser_min,
                 options.upper_lip_raiser_max},
                {MouthModel::kLowerLip, mouth.au_jaw, mouth.rate_jaw, options.jaw_drop_min, options.jaw_drop_max}};
    for (const auto& lip : lips) {
      double similarity;
      const Eigen::Vector2d d = MatchPart(mouth, lip.part, templates[lip.part], rectified, options, &similarity);
      if (similarity < result.similarity[lip.part]) {
        alpha[lip.unit] = ClampUnit(model_dy(d) / lip.rate, lip.lo, lip.hi);
        result.similarity[lip.part] = similarity;
        result.displacement[lip.part] = d;
      }
    }
  }
  // Not in the thesis, as for the lips: corners estimated far from where
  // they are can lose them for good (the rectified corner then shows
  // cheek, and the search moves on from there). Both are searched again
  // with the stretcher and the depressor at 0, and take that estimate
  // where the corners in view match better there.
  if (options.recheck_neutral_corners && (alpha[mouth.au_stretch] != 0.0 || alpha[mouth.au_depress] != 0.0)) {
    Eigen::VectorXd neutral = alpha;
    neutral[mouth.au_stretch] = neutral[mouth.au_depress] = 0.0;
    cv::Mat rectified;
    render(neutral, {MouthModel::kLeftCorner, MouthModel::kRightCorner}, &rectified);  // The corners only.
    Eigen::Vector2d d[MouthModel::kNumParts];
    double similarity[MouthModel::kNumParts] = {0, 0, 0, 0};
    for (int part : {MouthModel::kLeftCorner, MouthModel::kRightCorner}) {
      d[part] = MatchPart(mouth, part, templates[part], rectified, options, &similarity[part]);
    }
    follow_yaw(d);
    const auto in_view = [&](const double* s) {
      return (left_seen ? s[MouthModel::kLeftCorner] : 0.0) + (right_seen ? s[MouthModel::kRightCorner] : 0.0);
    };
    if (in_view(similarity) < in_view(result.similarity)) {
      double stretch, depress;
      corner_steps(d, &stretch, &depress);
      alpha[mouth.au_stretch] = ClampUnit(stretch, options.lip_stretcher_min, options.lip_stretcher_max);
      alpha[mouth.au_depress] =
          ClampUnit(depress, options.lip_corner_depressor_min, options.lip_corner_depressor_max);
      for (int part : {MouthModel::kLeftCorner, MouthModel::kRightCorner}) {
        result.similarity[part] = similarity[part];
        result.displacement[part] = d[part];
      }
    }
  }
  // Not in the thesis: a part that still matches far worse than it has been
  // matching is taken for hidden (an occluder), and its units keep their
  // values from before this frame (MouthMatchHistory). Judged after the
  // rounds, not in them: a lip that moved past its search in one frame is
  // found by the second round.
  if (history) {
    const auto hidden = [&](int part) { return result.similarity[part] > history->HoldAbove(part); };
    if (hidden(MouthModel::kUpperLip)) alpha[mouth.au_upper] = before_upper;
    if (hidden(MouthModel::kLowerLip)) alpha[mouth.au_jaw] = before_jaw;
    // Both lips hidden: the mouth's view is not to be read, and the corners
    // hold too.
    const bool lips_hidden = hidden(MouthModel::kUpperLip) && hidden(MouthModel::kLowerLip);
    if (lips_hidden || (left_seen && hidden(MouthModel::kLeftCorner)) ||
        (right_seen && hidden(MouthModel::kRightCorner))) {
      alpha[mouth.au_stretch] = before_stretch;
      alpha[mouth.au_depress] = before_depress;
    }
    history->Add(result.similarity, options);
  }
  return result;
}

}  // namespace facetrack
