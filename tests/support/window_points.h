// Hand-placed points for renderer tests: window coordinates on a W×H image under an identity
// view, each with a transfer value, turned into SplatPoints and FrameUniforms.
#pragma once

#include <array>
#include <random>
#include <vector>

#include "core/geom/point_set.h"
#include "core/render/frame.h"
#include "core/render/splat_points.h"
#include "core/shade/colormap.h"
#include "core/view/view.h"

namespace surf4::test {

// Points given by window coordinates on a W×H image: the view is the identity with NDC scale 1,
// so the position's x, y are the NDC. Frames lie in the screen plane (Is = fs = 1) and t picks a
// level of the colormap (gray by default), so a pixel's colour says which point it shows.
struct WindowPoints {
  int width, height;
  std::vector<std::array<float, 2>> window;
  std::vector<float> t;

  void add(float wx, float wy, float tv = 1.0f) {
    window.push_back({wx, wy});
    t.push_back(tv);
  }
  // NDC for a window coordinate (exact for power-of-two sizes) and back.
  float ndc_x(float wx) const { return (wx - 0.5f * width) / (0.5f * width); }
  float ndc_y(float wy) const { return (wy - 0.5f * height) / (0.5f * height); }
  void add_ndc(float nx, float ny, float tv = 1.0f) {
    add(nx * 0.5f * width + 0.5f * width, ny * 0.5f * height + 0.5f * height, tv);
  }
  SplatPoints points() const {
    PointSet ps;
    for (const auto& w : window) {
      const float rec[12] = {ndc_x(w[0]), ndc_y(w[1]), 0, 0, 1, 0, 0, 0, 0, 1, 0, 0};
      ps.data.insert(ps.data.end(), rec, rec + 12);
    }
    return make_splat_points(ps, t, {});
  }
  FrameUniforms uniforms(const char* colormap = "gray") const {
    View v;
    v.width = width;
    v.height = height;
    FrameUniforms u = frame_uniforms(v, shade::Illumination{0.0, 1.0, 1.0, 1.0}, *shade::find_colormap(colormap), 0.0, 1.0);
    u.view.ndc_scale = shade::vec2(1.0f, 1.0f);
    return u;
  }
};

// `count` points spread uniformly over the image, t in [0.5, 1).
inline WindowPoints random_points(int width, int height, int count, unsigned seed) {
  WindowPoints wp{width, height, {}, {}};
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < count; ++i) {
    const float nx = u(rng), ny = u(rng);
    wp.add_ndc(nx, ny, 0.5f + 0.5f * u(rng));
  }
  return wp;
}

}  // namespace surf4::test
