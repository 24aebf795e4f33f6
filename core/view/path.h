// Paths through the six Euler angles of docs/DESIGN.md §5 for the kaleidoscope (paper §5.4):
// the straight segment from one orientation to another, or a smooth Catmull-Rom curve through
// keyframes.
#pragma once

#include <array>
#include <vector>

namespace surf4 {

using EulerAngles = std::array<double, 6>;  // θ1..θ6 in degrees

class AnglePath {
 public:
  // The paper's segment: at(s) = (1 − s)·from + s·to, exactly.
  static AnglePath segment(const EulerAngles& from, const EulerAngles& to);
  // A uniform Catmull-Rom spline through `keyframes` (at least 2), each segment between two
  // keyframes taking an equal share of s. An open path starts and ends at rest (zero end
  // tangents, so it eases in and out); a closed one (last keyframe == first) has periodic
  // tangents, so a looping animation does not jerk where it wraps.
  static AnglePath catmull_rom(std::vector<EulerAngles> keyframes);

  // The angles at s in [0, 1] (clamped).
  EulerAngles at(double s) const;
  // Frame k of n (n >= 1) sits at s = k/(n − 1); a single frame sits at s = 0.
  std::vector<EulerAngles> frames(int n) const;

  bool closed() const;
  const std::vector<EulerAngles>& keyframes() const { return keys_; }

 private:
  std::vector<EulerAngles> keys_;
  bool spline_ = false;
};

}  // namespace surf4
