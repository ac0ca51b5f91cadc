// The paper's Algorithm 1 (collinearity-aware resampling), Table 3 parameters by default.
#pragma once

#include <vector>

#include "formats/geo/geometry.hpp"

namespace swath::coverage {

struct ResampleParams {
  double d_min_m = 0.10;
  double d_max_m = 0.5;
  double alpha_thr_deg = 0.01;
};

// 1) distance pass: keep p_i when >= d_min from the last kept point, split gaps > d_max evenly;
// 2) drop every interior vertex whose alpha_i (angle between chord p_{i+1}-p_{i-1} and step
//    p_i-p_{i-1}, Eq. 4) is <= alpha_thr, all evaluated on the pass-1 output;
// 3) re-insert evenly spaced points on every segment longer than d_max.
std::vector<Point2> resample(const std::vector<Point2>& w, const ResampleParams& params = {});

}  // namespace swath::coverage
