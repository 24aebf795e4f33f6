// The quality figures of `surf4 profile`: how well a sample covers S, measured against a dense
// reference sample (distances in R4), and how many pixels of the projected surface it misses.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/sample/nearest_grid.h"

namespace surf4 {

// Over the reference points q: d(q) = the distance from q to the nearest point of the sample.
// max approximates the one-sided Hausdorff distance from S to the sample (up to the
// reference's own spacing); p99 is the 99th percentile (nearest rank), mean the average.
struct CoverageStats {
  double max = 0, p99 = 0, mean = 0;
  std::size_t queries = 0;
};

// `reference`: 4 floats per point. An empty sample gives infinite distances.
CoverageStats coverage(const NearestGrid& sample, const std::vector<float>& reference);

// A binary mask (width × height, nonzero = set) closed by a (2r+1)² square: dilation then
// erosion, which fills gaps narrower than 2r + 1 pixels (a dense reference's own pinholes) and
// leaves the outline in place.
std::vector<uint8_t> close_mask(const std::vector<uint8_t>& mask, int width, int height, int r);

// The fraction of the footprint's pixels that `covered` leaves unset (0 for an empty footprint).
double hole_fraction(const std::vector<uint8_t>& footprint, const std::vector<uint8_t>& covered);

}  // namespace surf4
