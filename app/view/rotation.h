// The viewer's 4-D navigation as rotations: a 4x4 rotation composed by the mouse and keys,
// decomposed back into the six Euler angles of docs/DESIGN.md §5, so that the view's state is
// always a Scene (its angles) and every frame is what `surf4 render` draws at those angles.
#pragma once

#include <array>

#include "core/view/view.h"

namespace surf4::viewer {

using Angles = std::array<double, 6>;  // θ1..θ6 in degrees

// The angles θ1..θ6 with view_rotation(angles) = R (up to rounding) for any R in SO(4): a
// Givens decomposition in the order R = Rxy(θ6)·Ryz(θ5)·Rxy(θ4)·Rzw(θ3)·Ryz(θ2)·Rxy(θ1).
// θ1..θ3 turn R's last row (the observer vector r1) onto e_w; θ4, θ5 then turn the third row
// onto e_z; θ6 is what is left, a turn in the XY plane. Each angle is in (-180, 180].
Angles decompose_rotation(const Mat4d& R);

// R turned in screen coordinates: the rows (screen axes) i and j of R rotate into each other
// by `radians` (R' = R_ij(radians)·R). Screen axes: 0 = X, 1 = Y, 2 = the first hidden axis
// (observer Z), 3 = the second (observer W).
Mat4d turn_screen(const Mat4d& R, int i, int j, double radians);

// The view along a coordinate plane: k = 0..5 for XY, XZ, XW, YZ, YW, ZW (the screen's X and Y
// are the plane's two axes, in order).
Mat4d plane_view(int k);
// "XY", "XZ", ... for k = 0..5.
const char* plane_view_name(int k);

// The angles rounded to 1e-9 degree (so that a quarter turn made of steps reads 90, not
// 89.99999999999997, in the scene file) with -0 written as 0.
Angles tidy_angles(const Angles& a);

}  // namespace surf4::viewer
