#include <facetrack/tools/synth/head_renderer.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include <glog/logging.h>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <facetrack/tools/common/landmarks_io.h>
#include <facetrack/trackers/landmark_fit.h>

namespace facetrack {
namespace {

// The skirt: rings around the outline, as (spread from the centre in the
// frontal view, depth behind the outline vertex, opacity).
struct Ring {
  double spread;
  double depth;
  float alpha;
};
constexpr Ring kRings[] = {{1.22, 0.25, 1.0f}, {1.5, 0.5, 1.0f}, {1.85, 0.8, 0.0f}};
constexpr int kNumRings = sizeof(kRings) / sizeof(kRings[0]);
const Eigen::Vector2d kSkirtCentre(0.0, 0.05);  // Model units, the middle of the face.

// Boundary loops of a triangle mesh: edges used once, chained.
std::vector<std::vector<int>> BoundaryLoops(const std::vector<Eigen::Vector3i>& triangles) {
  std::map<std::pair<int, int>, int> count;
  for (const auto& t : triangles) {
    for (int k = 0; k < 3; ++k) {
      const int a = t[k], b = t[(k + 1) % 3];
      ++count[{std::min(a, b), std::max(a, b)}];
    }
  }
  std::multimap<int, int> next;
  for (const auto& [edge, n] : count) {
    if (n != 1) continue;
    next.insert({edge.first, edge.second});
    next.insert({edge.second, edge.first});
  }
  std::vector<std::vector<int>> loops;
  while (!next.empty()) {
    std::vector<int> loop = {next.begin()->first};
    int prev = -1;
    while (true) {
      const int cur = loop.back();
      auto range = next.equal_range(cur);
      int to = -1;
      for (auto it = range.first; it != range.second; ++it) {
        if (it->second != prev) {
          to = it->second;
          break;
        }
      }
      // Remove both directions of the edge taken.
      for (auto it = range.first; it != range.second; ++it) {
        if (it->second == to) {
          next.erase(it);
          break;
        }
      }
      auto back = next.equal_range(to);
      for (auto it = back.first; it != back.second; ++it) {
        if (it->second == cur) {
          next.erase(it);
          break;
        }
      }
      if (to < 0 || to == loop.front()) break;
      prev = cur;
      loop.push_back(to);
    }
    loops.push_back(loop);
  }
  return loops;
}

cv::Vec3f SampleBgr(const cv::Mat& image, double u, double v) {
  u = std::clamp(u, 0.0, image.cols - 1.0);
  v = std::clamp(v, 0.0, image.rows - 1.0);
  const int x0 = std::min(static_cast<int>(u), image.cols - 2 < 0 ? 0 : image.cols - 2);
  const int y0 = std::min(static_cast<int>(v), image.rows - 2 < 0 ? 0 : image.rows - 2);
  const int x1 = std::min(x0 + 1, image.cols - 1), y1 = std::min(y0 + 1, image.rows - 1);
  const float fx = static_cast<float>(u - x0), fy = static_cast<float>(v - y0);
  const cv::Vec3f a = image.at<cv::Vec3f>(y0, x0), b = image.at<cv::Vec3f>(y0, x1);
  const cv::Vec3f c = image.at<cv::Vec3f>(y1, x0), d = image.at<cv::Vec3f>(y1, x1);
  return (a * (1 - fx) + b * fx) * (1 - fy) + (c * (1 - fx) + d * fx) * fy;
}

}  // namespace

TexturedHead::TexturedHead(const CandideModel& model, const cv::Mat& photo, const Eigen::Matrix3Xd& model_shape,
                           const Pose& photo_pose)
    : num_model_vertices_(model.NumVertices()) {
  CHECK(photo.type() == CV_8UC3 || photo.type() == CV_8UC1);
  cv::Mat bgr = photo;
  if (photo.channels() == 1) cv::cvtColor(photo, bgr, cv::COLOR_GRAY2BGR);
  bgr.convertTo(texture_, CV_32FC3);

  const std::vector<std::vector<int>> loops = BoundaryLoops(model.triangles);
  CHECK_GE(loops.size(), 2u) << "expected the outline and the mouth as boundary loops";
  // The outline is the longest loop, the mouth the next.
  std::vector<std::vector<int>> sorted = loops;
  std::sort(sorted.begin(), sorted.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
  outline_ = sorted[0];
  mouth_loop_ = sorted[1];

  triangles_ = model.triangles;
  kind_.assign(triangles_.size(), kFace);
  const int n = model.NumVertices();
  const int m = static_cast<int>(outline_.size());
  // Skirt triangles between consecutive rings (ring 0 is the outline itself).
  auto ring_vertex = [&](int ring, int i) { return ring == 0 ? outline_[i % m] : n + (ring - 1) * m + (i % m); };
  for (int r = 0; r < kNumRings; ++r) {
    for (int i = 0; i < m; ++i) {
      triangles_.emplace_back(ring_vertex(r, i), ring_vertex(r + 1, i), ring_vertex(r + 1, i + 1));
      triangles_.emplace_back(ring_vertex(r, i), ring_vertex(r + 1, i + 1), ring_vertex(r, i + 1));
      kind_.push_back(kSkirt);
      kind_.push_back(kSkirt);
    }
  }
  // Mouth interior: a fan around the inner lips' centre.
  const int centre = n + kNumRings * m;
  for (size_t i = 0; i < mouth_loop_.size(); ++i) {
    triangles_.emplace_back(centre, mouth_loop_[i], mouth_loop_[(i + 1) % mouth_loop_.size()]);
    kind_.push_back(kMouth);
  }

  // Texture coordinates: the mesh at the photo's fit, projected with its pose.
  const Eigen::Matrix3Xd mesh = MeshVertices(model_shape);
  const PoseCamera<double> view(photo_pose.data(), Camera::WeakPerspective());  // The photo: a 2D fit.
  uv_.resize(mesh.cols());
  alpha_.assign(mesh.cols(), 1.0f);
  for (Eigen::Index i = 0; i < mesh.cols(); ++i) uv_[i] = view.Project(mesh.col(i));
  for (int r = 1; r <= kNumRings; ++r) {
    for (int i = 0; i < m; ++i) alpha_[n + (r - 1) * m + i] = kRings[r - 1].alpha;
  }
  // Winding seen from the front, on the neutral mesh with the mouth open (so
  // that the interior has area).
  const Eigen::Matrix3Xd frontal = MeshVertices(model.vertices);
  frontal_sign_.resize(triangles_.size());
  for (size_t t = 0; t < triangles_.size(); ++t) {
    const Eigen::Vector2d a = frontal.col(triangles_[t][0]).head<2>();
    const Eigen::Vector2d b = frontal.col(triangles_[t][1]).head<2>();
    const Eigen::Vector2d c = frontal.col(triangles_[t][2]).head<2>();
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    // Image y points down: the sign flips from model to image coordinates.
    frontal_sign_[t] = (kind_[t] == kMouth || std::abs(area) < 1e-6) ? 0 : (area > 0 ? -1 : 1);
  }
}

Eigen::Matrix3Xd TexturedHead::MeshVertices(const Eigen::Matrix3Xd& model_shape) const {
  const int n = num_model_vertices_;
  const int m = static_cast<int>(outline_.size());
  Eigen::Matrix3Xd mesh(3, n + kNumRings * m + 1);
  mesh.leftCols(n) = model_shape;
  for (int r = 0; r < kNumRings; ++r) {
    for (int i = 0; i < m; ++i) {
      const Eigen::Vector3d b = model_shape.col(outline_[i]);
      const Eigen::Vector2d xy = kSkirtCentre + kRings[r].spread * (b.head<2>() - kSkirtCentre);
      mesh.col(n + r * m + i) = Eigen::Vector3d(xy.x(), xy.y(), b.z() - kRings[r].depth);
    }
  }
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (int v : mouth_loop_) centre += model_shape.col(v);
  centre /= static_cast<double>(mouth_loop_.size());
  centre.z() -= 0.12;  // Behind the lips.
  mesh.col(n + kNumRings * m) = centre;
  return mesh;
}

TexturedHead::Frame TexturedHead::Render(const Eigen::Matrix3Xd& model_shape, const Pose& pose, const Camera& camera,
                                         const cv::Mat& background) const {
  CHECK(background.type() == CV_32FC3);
  const int width = background.cols, height = background.rows;
  const Eigen::Matrix3Xd mesh = MeshVertices(model_shape);
  const PoseCamera<double> view(pose.data(), camera);
  std::vector<Eigen::Vector2d> px(mesh.cols());
  std::vector<double> depth(mesh.cols());  // Toward the camera: larger is nearer.
  // Per vertex, 1 / its depth along the optical axis, in units of 1 / D:
  // screen-space weights times these, normalised, are the weights on the
  // surface (perspective-correct texturing). 1 under weak perspective.
  std::vector<double> inverse_depth(mesh.cols(), 1.0);
  for (Eigen::Index i = 0; i < mesh.cols(); ++i) {
    px[i] = view.Project(mesh.col(i));
    depth[i] = view.Rotate(mesh.col(i)).z();
    if (camera.pinhole()) inverse_depth[i] = 1.0 / (1.0 - depth[i] * view.inverse_distance);
  }

  cv::Mat color(height, width, CV_32FC3, cv::Scalar::all(0));
  cv::Mat alpha(height, width, CV_32FC1, cv::Scalar(0));
  cv::Mat zbuffer(height, width, CV_64FC1, cv::Scalar(-std::numeric_limits<double>::infinity()));
  cv::Mat kind(height, width, CV_8UC1, cv::Scalar(255));
  const cv::Vec3f mouth_color(38.f, 28.f, 52.f);
  for (size_t t = 0; t < triangles_.size(); ++t) {
    const int i0 = triangles_[t][0], i1 = triangles_[t][1], i2 = triangles_[t][2];
    const Eigen::Vector2d &a = px[i0], &b = px[i1], &c = px[i2];
    const double area = (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
    if (std::abs(area) < 1e-9) continue;
    if (frontal_sign_[t] != 0 && (area > 0 ? 1 : -1) != frontal_sign_[t]) continue;  // Back-facing.
    const int x0 = std::max(0, static_cast<int>(std::floor(std::min({a.x(), b.x(), c.x()}))));
    const int x1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({a.x(), b.x(), c.x()}))));
    const int y0 = std::max(0, static_cast<int>(std::floor(std::min({a.y(), b.y(), c.y()}))));
    const int y1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({a.y(), b.y(), c.y()}))));
    for (int y = y0; y <= y1; ++y) {
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d p(x, y);
        double w1 = ((p - a).x() * (c - a).y() - (p - a).y() * (c - a).x()) / area;
        double w2 = ((b - a).x() * (p - a).y() - (b - a).y() * (p - a).x()) / area;
        double w0 = 1.0 - w1 - w2;
        if (w0 < -1e-9 || w1 < -1e-9 || w2 < -1e-9) continue;
        if (camera.pinhole()) {
          // The surface point under the pixel, not the screen's affine mix.
          double s0 = w0 * inverse_depth[i0], s1 = w1 * inverse_depth[i1], s2 = w2 * inverse_depth[i2];
          const double sum = s0 + s1 + s2;
          w0 = s0 / sum;
          w1 = s1 / sum;
          w2 = s2 / sum;
        }
        const double z = w0 * depth[i0] + w1 * depth[i1] + w2 * depth[i2];
        double& zb = zbuffer.at<double>(y, x);
        if (z <= zb) continue;
        zb = z;
        if (kind_[t] == kMouth) {
          color.at<cv::Vec3f>(y, x) = mouth_color;
          alpha.at<float>(y, x) = 1.0f;
        } else {
          const Eigen::Vector2d uv = w0 * uv_[i0] + w1 * uv_[i1] + w2 * uv_[i2];
          color.at<cv::Vec3f>(y, x) = SampleBgr(texture_, uv.x(), uv.y());
          alpha.at<float>(y, x) = static_cast<float>(w0 * alpha_[i0] + w1 * alpha_[i1] + w2 * alpha_[i2]);
        }
        kind.at<uint8_t>(y, x) = kind_[t];
      }
    }
  }
  Frame frame;
  frame.bgr.create(height, width, CV_32FC3);
  for (int y = 0; y < height; ++y) {
    for (int x = 0; x < width; ++x) {
      const float al = alpha.at<float>(y, x);
      frame.bgr.at<cv::Vec3f>(y, x) = color.at<cv::Vec3f>(y, x) * al + background.at<cv::Vec3f>(y, x) * (1.0f - al);
    }
  }
  // The face is the model's own triangles and the mouth, not the skirt.
  cv::Mat skirt_or_empty;
  cv::compare(kind, static_cast<double>(kSkirt), skirt_or_empty, cv::CMP_GE);
  cv::Mat mouth;
  cv::compare(kind, static_cast<double>(kMouth), mouth, cv::CMP_EQ);
  frame.face_mask = ~skirt_or_empty | mouth;
  return frame;
}

bool LoadTexturedHead(const CandideModel& model, const std::string& photo_path, bool full_identity,
                      std::unique_ptr<TexturedHead>* head, Eigen::VectorXd* identity, std::string* error) {
  const cv::Mat photo = cv::imread(photo_path, cv::IMREAD_COLOR);
  if (photo.empty()) {
    *error = photo_path + ": cannot read the face photo";
    return false;
  }
  const std::string landmark_file = FindLandmarkFile(photo_path);
  if (landmark_file.empty()) {
    *error = photo_path + ": no .pts or .ljson landmark file beside it";
    return false;
  }
  std::vector<Eigen::Vector2d> landmarks;
  if (!ReadLandmarks(landmark_file, &landmarks, error)) return false;
  LandmarkFit fit;
  if (!FitModelToLandmarks(model, landmarks, LandmarkFitOptions(), &fit, error)) {
    *error = landmark_file + ": " + *error;
    return false;
  }
  *identity = Eigen::VectorXd::Zero(fit.shape.size());
  const int mouth = model.FindShapeUnit("mouth_vertical_position");
  if (full_identity) {
    *identity = fit.shape;
  } else if (mouth >= 0) {
    (*identity)[mouth] = fit.shape[mouth];
  }
  *head = std::make_unique<TexturedHead>(model, photo, model.Deform(fit.shape, fit.animation), fit.pose);
  return true;
}

}  // namespace facetrack
