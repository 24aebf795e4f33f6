// The reference renderer: a multithreaded, z-free CPU point splatter that runs the shared
// vertex and fragment source per point and composites as GL does with depth test off.
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "core/io/image_io.h"
#include "core/render/frame.h"
#include "core/render/point_rule.h"
#include "core/render/renderer.h"
#include "core/render/splat_points.h"

namespace surf4 {

class Splatter final : public Renderer {
 public:
  // threads <= 0: all cores. Images are identical for every thread count.
  explicit Splatter(int threads = 0);
  ~Splatter() override;

  using Renderer::render;
  // Renders one frame into `image` (Renderer::render_into). Reuses its buffers from frame to frame.
  void render_into(const SplatPoints& points, const FrameUniforms& uniforms, const SplatSettings& settings,
                   Image& image, SplatStats* stats = nullptr) override;
  // Keeps a reference to `points` (nothing to copy: the splatter reads the planes as they are).
  void upload(const SplatPoints& points) override;
  // Renders the points of the last upload (none: an empty point set).
  void draw_into(const FrameUniforms& uniforms, const SplatSettings& settings, Image& image,
                 SplatStats* stats = nullptr) override;

  std::string_view name() const override { return "raster"; }
  std::string description() const override;
  int threads() const override;
  bool concurrent_instances() const override { return true; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace surf4
