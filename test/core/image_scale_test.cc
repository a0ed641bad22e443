#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/core/image_scale.h>

#include <random>

#include <opencv2/imgproc.hpp>

using facetrack::Camera;
using facetrack::ImageScale;
using facetrack::Pose;
using facetrack::PoseCamera;

TEST_CASE("A pose and camera reduced by ImageScale project to the reduced image of the frame's projection",
          "[core][image_scale]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> angle(-0.5, 0.5), point(-0.6, 0.6);
  const Pose frame_pose(0.2, -0.3, 0.1, 390.0, 1100.0, 480.0);  // A face beside the axis of a 1920x1080 frame.
  for (const Camera& camera : {Camera::WeakPerspective(), Camera::Pinhole(1700.0, 1750.0, 959.5, 539.5)}) {
    for (double factor : {1.0, 1.5, 2.0, 2.5, 3.0}) {
      const ImageScale scale{factor};
      const Pose reduced_pose = scale.FromFrame(frame_pose);
      const Camera reduced_camera = scale.FromFrame(camera);
      const PoseCamera<double> full(frame_pose.data(), camera), reduced(reduced_pose.data(), reduced_camera);
      for (int i = 0; i < 20; ++i) {
        const Eigen::Vector3d g(point(rng), point(rng), 0.3 * point(rng));
        const Eigen::Vector2d expected = scale.FromFrame(full.Project(g));
        CHECK((reduced.Project(g) - expected).norm() < 1e-9);
      }
      // And back: the frame's pose and camera again.
      for (int k = 0; k < Pose::kSize; ++k) CHECK(scale.ToFrame(reduced_pose).params[k] == Approx(frame_pose.params[k]));
      CHECK(scale.ToFrame(reduced_camera).cx == Approx(camera.cx));
    }
  }
}

TEST_CASE("ImageScale maps pixel centres as cv::resize does, whole and half factors", "[core][image_scale]") {
  // A frame whose value is its x: the reduced pixel's value is the x of its
  // centre in the frame.
  cv::Mat ramp(12, 24, CV_32FC1);
  for (int y = 0; y < ramp.rows; ++y)
    for (int x = 0; x < ramp.cols; ++x) ramp.at<float>(y, x) = static_cast<float>(x + 100 * y);
  for (double factor : {1.5, 2.0, 2.5, 3.0, 4.0}) {
    const ImageScale scale{factor};
    cv::Mat reduced;
    const cv::Size size = scale.Reduced(ramp.size());
    // The frame's part that the reduced pixels cover, as the pipeline resizes it.
    cv::resize(ramp(scale.ToFrame(cv::Rect(cv::Point(), size))), reduced, size, 0, 0,
               scale.whole() ? cv::INTER_AREA : cv::INTER_LINEAR);
    for (int y = 0; y < reduced.rows; ++y) {
      for (int x = 0; x < reduced.cols; ++x) {
        const Eigen::Vector2d centre = scale.ToFrame(Eigen::Vector2d(x, y));
        CHECK(reduced.at<float>(y, x) == Approx(centre.x() + 100 * centre.y()));
      }
    }
  }
  // A box of the frame as the reduced pixels that overlap it, and back as the
  // frame pixels they cover, which hold it.
  const ImageScale three{3.0};
  const cv::Rect box(7, 4, 10, 5);
  const cv::Rect reduced = three.FromFrame(box);
  CHECK(reduced == cv::Rect(2, 1, 4, 2));
  CHECK((three.ToFrame(reduced) & box) == box);
  // A half factor's boxes start on even reduced pixels, whole frame pixels.
  const ImageScale half{1.5};
  const cv::Rect on_grain = half.OnGrain(cv::Rect(3, 5, 7, 4), cv::Rect(0, 0, 40, 30));
  CHECK(on_grain == cv::Rect(2, 4, 8, 6));
  CHECK(half.ToFrame(on_grain) == cv::Rect(3, 6, 12, 9));
}
