#include <facetrack/trackers/focal_estimator.h>

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <map>

#include <facetrack/core/option_check.h>

namespace facetrack {
namespace {

// The angle between the directions two poses turn the face to (the
// model's z axis rotated), degrees: a turn out of the picture's plane. A
// roll about the line of sight shows no depth, and is not counted.
double AngleBetweenDeg(const Pose& a, const Pose& b) {
  const Eigen::Vector3d za = RotationMatrix(a.rx(), a.ry(), a.rz()).col(2);
  const Eigen::Vector3d zb = RotationMatrix(b.rx(), b.ry(), b.rz()).col(2);
  return std::acos(std::clamp(za.dot(zb), -1.0, 1.0)) * kDegreesPerRadian;
}

// One focal length tried: each key frame's template error and pose there.
struct Trial {
  std::vector<double> zssd;
  std::vector<Pose> poses;
};

// The key frames fitted through `camera`, each from its tracked pose, to
// the template cut through it, without the points whose surface the key
// frame shows at a grazing angle or hides (GrazingPoints at its tracked
// pose). A fit that fails counts as uncorrelated.
Trial Try(const std::vector<FocalKeyFrame>& key_frames, const TemplateThrough& cut, const Eigen::Matrix3Xd& shape,
          const std::vector<Eigen::Vector3i>& triangles, const Camera& camera, const TemplateTrackerOptions& fit,
          double min_facing_cos) {
  const HeadTemplate head = cut(camera);
  const std::vector<Eigen::Vector3d> points = TemplatePoints(head, shape, triangles);
  Trial trial;
  for (const FocalKeyFrame& k : key_frames) {
    TemplateTrackState state = InitialTemplateState(head);
    state.outliers = GrazingPoints(head, shape, triangles, k.pose, camera, min_facing_cos);
    const TemplateResult r = RefinePose(k.smooth, head, points, state, k.pose, camera, fit);
    const bool usable = r.summary.usable && r.points_used > 0;
    trial.zssd.push_back(usable ? r.zssd : 2.0);
    trial.poses.push_back(usable ? r.pose : k.pose);
  }
  return trial;
}

// Each key frame's fit is the template tracker's, with more iterations and
// the model's depth as it is (a fitted depth gain would take up the
// perspective the search measures).
TemplateTrackerOptions KeyFrameFit(const TemplateTrackerOptions& templ, const FocalEstimatorOptions& options) {
  TemplateTrackerOptions fit = templ;
  fit.depth_gain_stddev = 0.0;
  fit.solve.max_iterations = options.max_iterations;
  // The points a key frame shows at a grazing angle or hides are left out
  // of its fits (as eq. 33's outliers are). Not eq. 33's own outliers of a
  // fit through the camera as it is: those are the points a wrong focal
  // length mismatches most, what the search measures (with them the set's
  // 0.6-width estimates were up to 56 % long).
  fit.remove_outliers = true;
  // For the same reason the start normalisation is over every point, not
  // the face's points of TemplateTrackerOptions::normalization_mads: a
  // wrong focal length's worst-matched points would fall out of it. (Not
  // measured apart: the set's estimates were taken with this in place.)
  fit.normalization_mads = 0.0;
  return fit;
}

// How `refinement`'s placement moved from `given`, and whether it did.
void Moved(const Pose& given, PlacementRefinement* refinement) {
  const Pose& at = refinement->placement;
  refinement->refined = at.params != given.params;
  refinement->scale_change = at.scale() / given.scale() - 1.0;
  refinement->dx = at.tx() - given.tx();
  refinement->dy = at.ty() - given.ty();
  refinement->droll = at.rz() - given.rz();
  refinement->drx = at.rx() - given.rx();
  refinement->dry = at.ry() - given.ry();
}

double MeanZssd(const Trial& trial) {
  double sum = 0.0;
  for (double z : trial.zssd) sum += z;
  return trial.zssd.empty() ? 0.0 : sum / trial.zssd.size();
}

// The focal length of least summed error over the key frames whose index
// has the parity `parity` (-1: all), from the trials: the best one and a
// parabola in ln f through it and its neighbours. *inside: the best is not
// the range's first or last.
double Minimum(const std::map<double, Trial>& trials, int parity, bool* inside) {
  std::vector<double> f, cost;
  for (const auto& [fx, trial] : trials) {
    double sum = 0.0;
    for (size_t k = 0; k < trial.zssd.size(); ++k) {
      if (parity < 0 || static_cast<int>(k % 2) == parity) sum += trial.zssd[k];
    }
    f.push_back(fx);
    cost.push_back(sum);
  }
  const size_t best = std::min_element(cost.begin(), cost.end()) - cost.begin();
  *inside = best > 0 && best + 1 < f.size();
  if (!*inside) return f[best];
  const double x0 = std::log(f[best - 1]), x1 = std::log(f[best]), x2 = std::log(f[best + 1]);
  const double y0 = cost[best - 1], y1 = cost[best], y2 = cost[best + 1];
  // The vertex of the parabola through the three points (unequal steps).
  const double d0 = (y1 - y0) / (x1 - x0), d1 = (y2 - y1) / (x2 - x1);
  const double curvature = (d1 - d0) / (x2 - x0);
  if (curvature <= 0.0) return f[best];
  const double vertex = 0.5 * (x0 + x1) - d0 / (2.0 * curvature);
  return std::exp(std::clamp(vertex, x0, x2));
}

}  // namespace

bool FocalEstimatorOptions::Check(std::string* error) const {
  return OptionCheck("focal estimate", error)
      .InRange("max_key_frames", max_key_frames, 4, 100)
      .Above("key_frame_turn_deg", key_frame_turn_deg, 0.0)
      .InRange("min_key_frames", min_key_frames, 4, max_key_frames)
      .Above("min_spread_deg", min_spread_deg, 0.0)
      .That(min_spread_deg <= 180.0, "min_spread_deg must be <= 180, got " + OptionValue(min_spread_deg))
      .Above("max_disagreement", max_disagreement, 0.0)
      .Above("max_template_error", max_template_error, 0.0)
      .That(min_widths > 0.0 && min_widths < max_widths, "range must have 0 < min_widths < max_widths, got " +
                                                             OptionValue(min_widths) + ".." + OptionValue(max_widths))
      .Above("coarse_step", coarse_step, 1.0)
      .Above("fine_step", fine_step, 1.0)
      .AtLeast("max_iterations", max_iterations, 1)
      .InRange("placement_rounds", placement_rounds, 0, 10)
      .Above("placement_scale_step", placement_scale_step, 0.0)
      .Above("placement_shift_px", placement_shift_px, 0.0)
      .Above("placement_roll_deg", placement_roll_deg, 0.0)
      .Above("placement_tilt_deg", placement_tilt_deg, 0.0)
      .AtLeast("placement_halvings", placement_halvings, 0)
      .ok();
}

std::string FocalEstimate::Describe() const {
  char text[240];
  if (!solved) {
    std::snprintf(text, sizeof(text), "focal length not estimated: %d key frames spanning %.0f deg", key_frames,
                  spread_deg);
  } else {
    std::snprintf(text, sizeof(text),
                  "focal length %.0f px (%s; halves %.0f and %.0f px) from %d key frames spanning %.0f deg, "
                  "template error %.3f, %d focal lengths tried in %.0f ms",
                  fx, trusted ? "used" : "not trusted", halves_fx[0], halves_fx[1], key_frames, spread_deg, zssd,
                  evaluations, time_ms);
  }
  return text;
}

std::string PlacementRefinement::Describe() const {
  char text[240];
  if (!refined) {
    std::snprintf(text, sizeof(text), "placement not refined: template error %.4f, %d placements tried", before,
                  evaluations);
  } else {
    char tilt[64] = "";
    if (drx != 0.0 || dry != 0.0) {
      std::snprintf(tilt, sizeof(tilt), ", tilt %+.2f, %+.2f deg", drx * kDegreesPerRadian, dry * kDegreesPerRadian);
    }
    std::snprintf(text, sizeof(text),
                  "placement refined: scale %+.1f %%, position %+.1f, %+.1f px, roll %+.2f deg%s, template error "
                  "%.4f -> %.4f, %d placements tried in %.0f ms",
                  100.0 * scale_change, dx, dy, droll * kDegreesPerRadian, tilt, before, after, evaluations, time_ms);
  }
  return text;
}

double RotationSpreadDeg(const std::vector<FocalKeyFrame>& key_frames) {
  double spread = 0.0;
  for (size_t i = 0; i < key_frames.size(); ++i) {
    for (size_t j = i + 1; j < key_frames.size(); ++j) {
      spread = std::max(spread, AngleBetweenDeg(key_frames[i].pose, key_frames[j].pose));
    }
  }
  return spread;
}

bool EnoughTurn(const std::vector<FocalKeyFrame>& key_frames, const FocalEstimatorOptions& options) {
  return static_cast<int>(key_frames.size()) >= options.min_key_frames &&
         RotationSpreadDeg(key_frames) >= options.min_spread_deg;
}

bool WantsKeyFrame(const std::vector<FocalKeyFrame>& key_frames, const Pose& pose,
                   const FocalEstimatorOptions& options) {
  if (static_cast<int>(key_frames.size()) >= options.max_key_frames) return false;
  for (const FocalKeyFrame& k : key_frames) {
    if (AngleBetweenDeg(k.pose, pose) < options.key_frame_turn_deg) return false;
  }
  return true;
}

FocalEstimate EstimateFocalLength(const std::vector<FocalKeyFrame>& key_frames, const TemplateThrough& cut,
                                  const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
                                  const Camera& camera, int width, const TemplateTrackerOptions& templ,
                                  const FocalEstimatorOptions& options) {
  CHECK(camera.pinhole()) << "the focal estimate needs a pinhole camera";
  const auto t0 = std::chrono::steady_clock::now();
  FocalEstimate estimate;
  estimate.key_frames = static_cast<int>(key_frames.size());
  estimate.spread_deg = RotationSpreadDeg(key_frames);
  if (!EnoughTurn(key_frames, options)) return estimate;

  const TemplateTrackerOptions fit = KeyFrameFit(templ, options);
  const double aspect = camera.fy / camera.fx;
  std::map<double, Trial> trials;
  auto try_at = [&](double fx) {
    Camera c = camera;
    c.fx = fx;
    c.fy = fx * aspect;
    return trials.emplace(fx, Try(key_frames, cut, shape, triangles, c, fit, options.min_facing_cos)).first;
  };
  // Coarse over the range, then fine around the best.
  const double low = options.min_widths * width, high = options.max_widths * width;
  for (double fx = low; fx <= high * 1.0001; fx *= options.coarse_step) try_at(fx);
  bool inside = false, inside_even = false, inside_odd = false;
  const double coarse = Minimum(trials, -1, &inside);
  for (double fx = coarse / options.coarse_step * options.fine_step; fx < coarse * options.coarse_step;
       fx *= options.fine_step) {
    if (fx > low && fx < high) try_at(fx);
  }
  estimate.fx = Minimum(trials, -1, &inside);
  // The halves' estimates, for the trust.
  estimate.halves_fx[0] = Minimum(trials, 0, &inside_even);
  estimate.halves_fx[1] = Minimum(trials, 1, &inside_odd);
  estimate.disagreement = std::abs(std::log(estimate.halves_fx[0] / estimate.halves_fx[1]));
  const Trial at = try_at(estimate.fx)->second;
  estimate.evaluations = static_cast<int>(trials.size());
  estimate.poses = at.poses;
  estimate.zssd = MeanZssd(at);
  estimate.solved = true;
  estimate.trusted = inside && inside_even && inside_odd && estimate.disagreement <= options.max_disagreement &&
                     estimate.zssd <= options.max_template_error;
  estimate.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return estimate;
}

std::vector<FocalKeyFrame> KeyFramesFrom(const std::vector<FocalKeyFrame>& key_frames, const Pose& from,
                                         const Pose& to) {
  std::vector<FocalKeyFrame> turned = key_frames;
  for (FocalKeyFrame& k : turned) k.pose = TrackedFrom(k.pose, from, to);
  return turned;
}

PlacementRefinement RefinePlacement(const std::vector<FocalKeyFrame>& key_frames, const TemplateAt& cut,
                                    const Eigen::Matrix3Xd& shape, const std::vector<Eigen::Vector3i>& triangles,
                                    const Camera& camera, const Pose& placement, const TemplateTrackerOptions& templ,
                                    const FocalEstimatorOptions& options, bool search_tilt) {
  constexpr int kMaxStepsOneWay = 5;  // At the first step: 10 % of the scale, 10 px, 5 degrees of roll, 10 of tilt.
  const auto t0 = std::chrono::steady_clock::now();
  const TemplateTrackerOptions fit = KeyFrameFit(templ, options);
  PlacementRefinement result;
  auto cost = [&](const Pose& p) {
    ++result.evaluations;
    const TemplateThrough at = [&](const Camera& c) { return cut(c, p); };
    // A tilt moved by several degrees leaves the key frames' tracked poses
    // beyond their fits' reach: they start turned with the placement.
    const std::vector<FocalKeyFrame> from = search_tilt ? KeyFramesFrom(key_frames, placement, p) : key_frames;
    return MeanZssd(Try(from, at, shape, triangles, camera, fit, options.min_facing_cos));
  };
  result.placement = placement;
  result.before = result.after = cost(placement);
  const int params[6] = {Pose::kScale, Pose::kTx, Pose::kTy, Pose::kRz, Pose::kRx, Pose::kRy};
  const double tilt = options.placement_tilt_deg * kRadiansPerDegree;
  double step[6] = {options.placement_scale_step * placement.scale(),
                    options.placement_shift_px,
                    options.placement_shift_px,
                    options.placement_roll_deg * kRadiansPerDegree,
                    tilt,
                    tilt};
  const int searched = search_tilt ? 6 : 4;
  for (int round = 0; round <= options.placement_halvings; ++round) {
    for (int j = 0; j < searched; ++j) {
      // A step each way; the way that improves is taken again while it
      // improves.
      for (double sign : {-1.0, 1.0}) {
        bool moved = false;
        for (int k = 0; k < kMaxStepsOneWay; ++k) {
          Pose p = result.placement;
          p.params[params[j]] += sign * step[j];
          const double c = cost(p);
          if (c >= result.after) break;
          result.after = c;
          result.placement = p;
          moved = true;
        }
        if (moved) break;
      }
    }
    for (double& s : step) s *= 0.5;
  }
  Moved(placement, &result);
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return result;
}

FocalEstimate RefinePlacementAndFocal(const FocalEstimate& estimate, const std::vector<FocalKeyFrame>& key_frames,
                                      const TemplateAt& cut, const Eigen::Matrix3Xd& shape,
                                      const std::vector<Eigen::Vector3i>& triangles, const Camera& camera, int width,
                                      const TemplateTrackerOptions& templ, const FocalEstimatorOptions& options,
                                      Pose* placement, bool search_tilt) {
  // An estimate the template does not explain, at a placement whose tilt is
  // searched: a turn the landmarks misread is one reason. It gets one round
  // more than a trusted one, the first through `camera`'s own focal length.
  const bool unexplained =
      search_tilt && estimate.solved && !estimate.trusted && estimate.zssd > options.max_template_error;
  if (!estimate.trusted && !unexplained) return estimate;
  const auto t0 = std::chrono::steady_clock::now();
  FocalEstimate best = estimate;
  Pose at = *placement;
  int evaluations = 0, focal_evaluations = estimate.evaluations;
  const double aspect = camera.fy / camera.fx;
  // The key frames as tracked from a placement: turned with it where its
  // tilt is searched (RefinePlacement).
  const auto tracked_from = [&](const Pose& to) {
    return search_tilt ? KeyFramesFrom(key_frames, *placement, to) : key_frames;
  };
  const int rounds = options.placement_rounds + (unexplained ? 1 : 0);
  for (int round = 0; round < rounds; ++round) {
    Camera through = camera;
    if (best.trusted) {
      through.fx = best.fx;
      through.fy = best.fx * aspect;
    }
    const PlacementRefinement moved =
        RefinePlacement(tracked_from(at), cut, shape, triangles, through, at, templ, options, search_tilt);
    evaluations += moved.evaluations;
    if (!(moved.after < moved.before)) break;  // Nowhere better.
    const TemplateThrough cut_there = [&](const Camera& c) { return cut(c, moved.placement); };
    const FocalEstimate next =
        EstimateFocalLength(tracked_from(moved.placement), cut_there, shape, triangles, through, width, templ, options);
    focal_evaluations += next.evaluations;
    if (!next.trusted) break;
    best = next;
    at = moved.placement;
  }
  if (at.params == placement->params) {
    FocalEstimate unmoved = estimate;
    unmoved.placement.placement = *placement;
    unmoved.placement.before = unmoved.placement.after = estimate.zssd;
    unmoved.placement.evaluations = evaluations;
    return unmoved;
  }
  best.placement.placement = at;
  Moved(*placement, &best.placement);
  best.placement.before = estimate.zssd;
  best.placement.after = best.zssd;
  best.placement.evaluations = evaluations;
  best.evaluations = focal_evaluations;
  best.placement.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  best.time_ms = estimate.time_ms + best.placement.time_ms;
  *placement = at;
  return best;
}

}  // namespace facetrack
