#pragma once

#include <Eigen/Core>
#include <string>
#include <utility>
#include <vector>

namespace facetrack {

// One deformation unit of the CANDIDE-3 model: an animation unit (a column of
// A in thesis eq. 5) or a shape unit (a column of S). Sparse: only the vertices
// it moves, each with its displacement per unit of the parameter, in model
// units.
struct DeformationUnit {
  std::string name;         // As the .wfm comment line gives it: "AUV11 Jaw drop (AU26/27)".
  std::string column_name;  // Normalised (docs/conventions.md): "jaw_drop"; "raise_l_i_eyebrow".
  std::vector<std::pair<int, Eigen::Vector3d>> displacements;  // (vertex index, dx dy dz).
};

// The CANDIDE-3 wireframe model (thesis section 3.2) as read from a .wfm file.
// The face's half width in model units (it spans x in [-0.61, 0.61];
// docs/conventions.md): the scale error's lever and the face's width in
// pixels, 2 * kModelHalfWidth * s.
constexpr double kModelHalfWidth = 0.61;

// Model frame as in docs/conventions.md: x toward the subject's left, y up, z
// toward the camera.
struct CandideModel {
  Eigen::Matrix3Xd vertices;                     // The base shape g0 of eq. 5, one column per vertex.
  std::vector<Eigen::Vector3i> triangles;        // Vertex indices, as in the file.
  std::vector<DeformationUnit> animation_units;  // A of eq. 5, file order.
  std::vector<DeformationUnit> shape_units;      // S of eq. 5, file order.
  // The file's parameter sections: (unit index, value) rows.
  std::vector<std::pair<int, double>> animation_parameters;
  std::vector<std::pair<int, double>> shape_parameters;
  // The GLOBAL MOTION section: rotation, scale and translation rows (x y z each).
  Eigen::Vector3d global_rotation = Eigen::Vector3d::Zero();
  Eigen::Vector3d global_scale = Eigen::Vector3d::Ones();
  Eigen::Vector3d global_translation = Eigen::Vector3d::Zero();

  int NumVertices() const { return static_cast<int>(vertices.cols()); }
  int NumTriangles() const { return static_cast<int>(triangles.size()); }

  // Index of the animation / shape unit with this name, or -1. The name is
  // compared after NormalizeUnitName(), so "Jaw drop", "jaw_drop" and the full
  // comment "AUV11 Jaw drop (AU26/27)" all find AUV11.
  int FindAnimationUnit(const std::string& name) const;
  int FindShapeUnit(const std::string& name) const;

  // The deformed shape g = g0 + S*sigma + A*alpha (thesis eq. 5). sigma has one
  // entry per shape unit, alpha one per animation unit (CHECKed).
  Eigen::Matrix3Xd Deform(const Eigen::VectorXd& sigma, const Eigen::VectorXd& alpha) const;
  // Adds weight * unit to shape in place (one term of eq. 5).
  static void AddUnit(const DeformationUnit& unit, double weight, Eigen::Matrix3Xd* shape);
};

// The column name of a unit (docs/conventions.md, "AU column names"): lower
// case, parenthesised FACS numbers and the AUVn / FAPn prefix dropped, spaces
// to underscores. "AUV0   Upper lip raiser (AU10)" -> "upper_lip_raiser",
// "FAP 3 open_jaw" -> "open_jaw", "Mouth vertical position" ->
// "mouth_vertical_position".
std::string NormalizeUnitName(const std::string& name);

}  // namespace facetrack
