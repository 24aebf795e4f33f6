// The 4-D view of docs/DESIGN.md §5: six Euler angles -> the rotation R, the screen rows m1 m2 and
// observer vectors r1 r2, the map Φ(p) = Π(γR(p − c)), and fitting γ and c to an image.
#pragma once

#include <array>
#include <cstddef>

#include "core/geom/point_set.h"

namespace surf4 {

// Row-major 4x4 in double: R[i][j] is row i, column j (axes 0..3 = x, y, z, w).
using Mat4d = std::array<std::array<double, 4>, 4>;
using Vec4d = std::array<double, 4>;

Mat4d identity4();
Mat4d multiply(const Mat4d& a, const Mat4d& b);
// R_ij(θ) of docs/DESIGN.md §5: the identity except R[i][i] = R[j][j] = cos θ, R[i][j] = −sin θ,
// R[j][i] = sin θ.
Mat4d plane_rotation(int i, int j, double radians);
// R = Rxy(θ6)·Ryz(θ5)·Rxy(θ4)·Rzw(θ3)·Ryz(θ2)·Rxy(θ1), angles θ1..θ6 in degrees.
Mat4d view_rotation(const std::array<double, 6>& degrees);

// The screen square [-kScreenHalfExtent, kScreenHalfExtent]² of Φ's plane fills the image's
// shorter side at γ = 1, so γ = 1, c = 0 shows the default domain [-2,2]⁴ with a margin.
inline constexpr double kScreenHalfExtent = 2.2;

// What the user asks for.
struct ViewSpec {
  std::array<double, 6> angles_deg{};  // θ1..θ6
  bool fit = true;                     // fit γ and c to the points (otherwise scale/center)
  double scale = 1.0;                  // γ
  Vec4d center{};                      // c
  int width = 1024, height = 1024;     // image size in pixels
};

// A resolved view: everything the vertex and fragment stages need.
struct View {
  Mat4d rotation = identity4();
  double scale = 1.0;
  Vec4d center{};
  int width = 1024, height = 1024;
  std::array<double, 6> angles_deg{};

  Vec4d row(int i) const { return rotation[i]; }
  Vec4d m1() const { return rotation[0]; }  // screen X
  Vec4d m2() const { return rotation[1]; }  // screen Y
  Vec4d r2() const { return rotation[2]; }  // observer Z (second observer vector)
  Vec4d r1() const { return rotation[3]; }  // observer W (first observer vector)
  // Φ(p) in screen units: (γ⟨m1, p − c⟩, γ⟨m2, p − c⟩).
  std::array<double, 2> project(const Vec4d& p) const;
  // NDC = Φ(p) times this, per axis (square pixels; the shorter side spans ±kScreenHalfExtent).
  std::array<double, 2> ndc_scale() const;
};

// The margin left by fitting: projections fill this fraction of the half-extent.
inline constexpr double kFitMargin = 0.94;

// Resolves a ViewSpec. With spec.fit, γ and c are chosen so the projections of all points
// (or of the domain-sized default when `points` is empty) are centred and fill the image
// up to kFitMargin; c is then the 4-D point c = xm·m1 + ym·m2 over the centre (xm, ym)
// of the projected bounding box. Parallel over the points; deterministic.
View resolve_view(const ViewSpec& spec, const PointSet* points = nullptr);

}  // namespace surf4
