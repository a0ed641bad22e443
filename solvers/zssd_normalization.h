#pragma once

namespace facetrack {

// The normalisation of the ZSSD-N residual, taken from the previous fitted
// frame (thesis eq. 30 to 32) so that it is computed once per solve.
struct ZssdNormalization {
  double template_mean = 0.0;  // mean of I_T over the template points.
  double image_mean = 0.0;     // mean of I(W(x, a_{t-1})) in the previous fitted frame.
  double v = 1.0;              // eq. 31: sqrt(c * sum (I_T - mean)^2 * sum (I - mean)^2), with c of eq. 32. > 0.
  double image_gain = 1.0;     // Multiplies the zero-mean image term: 1 in the thesis; sigma_T / sigma_I makes the
                               // residual blind to a change of contrast (docs/decisions.md). > 0.
};

}  // namespace facetrack
