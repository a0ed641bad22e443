#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <memory>
#include <string>
#include <vector>

#include <facetrack/core/candide_model.h>
#include <facetrack/core/camera.h>
#include <facetrack/core/pose.h>

namespace facetrack {

// CANDIDE-3 textured from a photo, with a skirt of extra triangles around its
// outline that carries the rest of the head (hair, ears, neck) and fades into
// the background, and a dark mouth interior that shows when the lips part.
class TexturedHead {
 public:
  // photo: 8-bit grey or BGR. model_shape: the model fitted to the photo
  // (CandideModel::Deform of the fit), photo_pose its pose.
  TexturedHead(const CandideModel& model, const cv::Mat& photo, const Eigen::Matrix3Xd& model_shape,
               const Pose& photo_pose);

  struct Frame {
    cv::Mat bgr;        // CV_32FC3, 0..255.
    cv::Mat face_mask;  // CV_8UC1, 255 where the face itself (not skirt) is visible.
  };

  // Renders the head with the model deformed to `model_shape` (3 x 113) at
  // `pose` over `background` (CV_32FC3, the frame's size), through `camera`
  // (core/camera.h), whose pose numbers mean the same under both models,
  // so that the ground truth is the same six numbers for either.
  Frame Render(const Eigen::Matrix3Xd& model_shape, const Pose& pose, const Camera& camera,
               const cv::Mat& background) const;

  int NumMeshVertices() const { return static_cast<int>(uv_.size()); }

 private:
  enum Kind : uint8_t { kFace = 0, kSkirt = 1, kMouth = 2 };
  // The full mesh's vertices for a model shape: the model's, then the skirt
  // rings, then the mouth centre.
  Eigen::Matrix3Xd MeshVertices(const Eigen::Matrix3Xd& model_shape) const;

  int num_model_vertices_ = 0;
  cv::Mat texture_;  // CV_32FC3.
  std::vector<Eigen::Vector3i> triangles_;
  std::vector<Kind> kind_;           // Per triangle.
  std::vector<int> frontal_sign_;    // Per triangle: winding seen from the front (+1, -1; 0 two-sided).
  std::vector<Eigen::Vector2d> uv_;  // Per mesh vertex: texture pixel.
  std::vector<float> alpha_;         // Per mesh vertex: opacity over the background.
  std::vector<int> outline_;         // The model's outline loop (vertex indices).
  std::vector<int> mouth_loop_;      // The inner-lip loop.
};

// A face photo made ready for rendering: its landmarks (the .pts or .ljson
// beside it) fitted with FitModelToLandmarks(), the texture mapped through
// the fit. `identity` gets the shape units the head is rendered with: all of
// the fit's when full_identity, else only the mouth's vertical position (the
// one shape unit the tracker estimates, so that the true pose is the pose of
// the tracker's model). false with a message naming the file.
bool LoadTexturedHead(const CandideModel& model, const std::string& photo_path, bool full_identity,
                      std::unique_ptr<TexturedHead>* head, Eigen::VectorXd* identity, std::string* error);

}  // namespace facetrack
