// Loads the model with the installed library and projects a vertex: proves
// that headers, libraries and their dependencies come with find_package.
#include <cstdio>

#include "core/pose.h"
#include "core/wfm_parser.h"
#include "trackers/landmark_fit.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer MODEL.wfm\n");
    return 2;
  }
  facetrack::CandideModel model;
  std::string error;
  if (!facetrack::LoadWfm(argv[1], &model, &error)) {
    std::fprintf(stderr, "%s\n", error.c_str());
    return 1;
  }
  const Eigen::Vector2d p = facetrack::ProjectWeakPerspective(facetrack::Pose(0, 0, 0, 100, 320, 240),
                                                              Eigen::Vector3d(model.vertices.col(17)));
  facetrack::LandmarkFitOptions options;
  std::printf("consumer: %d vertices, %d triangles; vertex 17 at (%.1f, %.1f); fit options %s\n", model.NumVertices(),
              model.NumTriangles(), p.x(), p.y(), options.Check(&error) ? "valid" : "invalid");
  return 0;
}
