#include "core/landmarks.h"

namespace facetrack {

const std::vector<LandmarkCorrespondence>& Ibug68ToCandide() {
  // {CANDIDE vertex, {iBUG landmark(s)}}. Subject's right is image left,
  // CANDIDE x < 0.
  static const std::vector<LandmarkCorrespondence> kTable = {
      // Jaw line: the model's outline vertices.
      {62, {0, -1}},
      {61, {2, -1}},
      {63, {5, -1}},
      {65, {7, -1}},
      {10, {8, -1}},
      {32, {9, -1}},
      {30, {11, -1}},
      {28, {14, -1}},
      {29, {16, -1}},
      // Eyebrows: outer, middle, inner.
      {48, {17, -1}},
      {49, {19, -1}},
      {50, {21, -1}},
      {17, {22, -1}},
      {16, {24, -1}},
      {15, {26, -1}},
      // Nose: tip, below the tip, nostrils.
      {5, {30, -1}},
      {6, {33, -1}},
      {112, {31, -1}},
      {111, {35, -1}},
      // Eyes: corners, and the eyelid middles.
      {53, {36, -1}},
      {56, {39, -1}},
      {23, {42, -1}},
      {20, {45, -1}},
      {52, {37, 38}},
      {57, {40, 41}},
      {19, {43, 44}},
      {24, {46, 47}},
      // Mouth: outer corners, upper lip top, lower lip bottom, upper lip sides,
      // lower lip sides, inner lip middles.
      {64, {48, -1}},
      {31, {54, -1}},
      {7, {51, -1}},
      {8, {57, -1}},
      {80, {50, -1}},
      {79, {52, -1}},
      {86, {58, -1}},
      {85, {56, -1}},
      {87, {62, -1}},
      {40, {66, -1}},
  };
  return kTable;
}

}  // namespace facetrack
