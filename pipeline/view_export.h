// A view handed to 3-D tools (MeshLab, ParaView, Blender, CloudCompare): the drawn points after
// the view's rotation as a coloured PLY cloud, screen x and y, one hidden axis as depth
// (docs/DESIGN.md §5), the other hidden coordinate and the transfer value as extra properties,
// and each point's rendered colour.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

#include "core/view/view.h"
#include "pipeline/scene_render.h"

namespace surf4 {

// Which hidden axis of the view becomes the cloud's z: Z (the observer vector r2, row 3 of R)
// or W (r1, row 4).
enum class ExportDepth { Z, W };
std::optional<ExportDepth> parse_export_depth(std::string_view name);

// The binary little-endian PLY of the points of `prepared` that `view` draws (those whose
// centre falls inside the image: for point splats, the points that cover a pixel), in the
// points' order: float x y z hidden t, uchar red green blue. x, y = γ⟨m1, p − c⟩, γ⟨m2, p − c⟩
// (screen units, y up); z = γ⟨r2, p − c⟩ with depth Z, γ⟨r1, p − c⟩ with W; hidden = the other;
// t the transfer value; the colour the point's shaded colour, rounded as an 8-bit image
// stores it (for `over` with 1-pixel points: the pixel it wins). `count` receives the number
// of vertices.
std::string view_cloud_ply(const PreparedScene& prepared, const View& view, ExportDepth depth, std::size_t* count = nullptr);

}  // namespace surf4
