#include <facetrack/test/catch.h>  // First: see the header.

#include <facetrack/core/candide_model.h>


#include <facetrack/test/core/test_data.h>

using facetrack::test::Candide;

TEST_CASE("CANDIDE-3.1.6 loads with its vertices, triangles and named units", "[core]") {
  const facetrack::CandideModel& m = Candide();
  CHECK(m.NumVertices() == 113);
  CHECK(m.NumTriangles() == 184);
  CHECK(m.animation_units.size() == 65);  // 11 AUVs and 54 FAPs.
  CHECK(m.shape_units.size() == 14);
  // Model frame (docs/conventions.md): vertex 17, the left inner eyebrow, at x = +0.13.
  CHECK(m.vertices(0, 17) == Approx(0.13));
  CHECK(m.animation_units[1].name == "AUV11 Jaw drop (AU26/27)");
  CHECK(m.animation_units[1].column_name == "jaw_drop");
  CHECK(m.shape_units[10].column_name == "mouth_vertical_position");
  CHECK(m.global_scale == Eigen::Vector3d::Ones());
  CHECK(m.animation_parameters.empty());
}

TEST_CASE("The ten units of the thesis's trackers are found by their column names", "[core]") {
  const facetrack::CandideModel& m = Candide();
  const char* names[] = {"upper_lip_raiser",  "jaw_drop",          "lip_stretcher",     "lip_corner_depressor",
                         "raise_l_i_eyebrow", "raise_l_m_eyebrow", "raise_l_o_eyebrow", "raise_r_i_eyebrow",
                         "raise_r_m_eyebrow", "raise_r_o_eyebrow"};
  for (const char* name : names) {
    INFO(name);
    CHECK(m.FindAnimationUnit(name) >= 0);
  }
  CHECK(m.FindAnimationUnit("jaw drop") == 1);
  CHECK(m.FindAnimationUnit("Jaw drop") == 1);
  CHECK(m.FindAnimationUnit("AUV11 Jaw drop (AU26/27)") == 1);
  CHECK(m.FindAnimationUnit("raise_l_i_eyebrow") == m.FindAnimationUnit("FAP31 raise_l_i_eyebrow"));
  CHECK(m.FindAnimationUnit("no such unit") == -1);
  CHECK(m.FindShapeUnit("mouth vertical position") == 10);
  // FAP31 moves vertex 17 straight up by one model unit per unit of alpha.
  const auto& brow = m.animation_units[m.FindAnimationUnit("raise_l_i_eyebrow")];
  REQUIRE(brow.displacements.size() == 1);
  CHECK(brow.displacements[0].first == 17);
  CHECK(brow.displacements[0].second == Eigen::Vector3d(0, 1, 0));
}

TEST_CASE("NormalizeUnitName follows the conventions' column names", "[core]") {
  using facetrack::NormalizeUnitName;
  CHECK(NormalizeUnitName("AUV0   Upper lip raiser (AU10)") == "upper_lip_raiser");
  CHECK(NormalizeUnitName("AUV14 Lip corner depressor (AU13/15)") == "lip_corner_depressor");
  CHECK(NormalizeUnitName("FAP 3 open_jaw") == "open_jaw");
  CHECK(NormalizeUnitName("FAP36 raise_r_o_eyebrow") == "raise_r_o_eyebrow");
  CHECK(NormalizeUnitName("Eyes, width") == "eyes_width");
}

TEST_CASE("Deform adds the units' displacements (eq. 5)", "[core]") {
  const facetrack::CandideModel& m = Candide();
  Eigen::VectorXd sigma = Eigen::VectorXd::Zero(m.shape_units.size());
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(m.animation_units.size());
  CHECK(m.Deform(sigma, alpha) == m.vertices);
  alpha[m.FindAnimationUnit("jaw_drop")] = 0.5;
  sigma[m.FindShapeUnit("mouth_vertical_position")] = 0.2;
  const Eigen::Matrix3Xd g = m.Deform(sigma, alpha);
  // Vertex 8 (lower lip): jaw drop (0, -0.26, -0.05) and mouth position (0, 0.1, 0).
  const Eigen::Vector3d expected =
      m.vertices.col(8) + 0.5 * Eigen::Vector3d(0, -0.26, -0.05) + 0.2 * Eigen::Vector3d(0, 0.1, 0);
  CHECK((g.col(8) - expected).norm() < 1e-12);
  // A vertex neither unit moves (17, an eyebrow) stays.
  CHECK(g.col(17) == m.vertices.col(17));
}
