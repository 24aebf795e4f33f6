// The scene schema: every parameter of a render, one row each. The Scene struct, its defaults,
// the TOML file's keys and types, the command line's options and their help, and the checks
// of each value are all generated from these rows (core/scene/scene.h), so a new render
// option is one line here.
//
// X(section, name, type, default, info):
//   section  the TOML table the key lives in; also the help group of its option
//   name     the member of Scene and the key in the file; the option is --name with '-' for '_'
//   type     std::string, int, uint64_t, double, bool, a named enum (core/util/enum_names.h),
//            std::array<double, N> (a list of N numbers), or std::optional of a number or list
//            (absent: "not given", e.g. fit the view to the points)
//   default  the value when neither the file nor the command line gives one
//   info     a FieldInfo: help text and limits (core/scene/scene.h)
//
// The sections, in file order: [surface] [sampling] [view] [light] [colour] [image].
// Note: the commas in a default must sit inside parentheses (the preprocessor splits on the
// others).
#pragma once

// clang-format off
#define SURF4_SCENE_FIELDS(X)                                                                                    \
  /* [surface]: exactly one of f, preset, points, g (giving one on the command line clears the others) */          \
  X(surface, f, std::string, "",                                                                                 \
    field("the map F as comma-separated expressions in x y z w, e.g. \"y - 2*z*w, x - z^2 + w^2\""))            \
  X(surface, preset, std::string, "", field("a gallery preset by name (see `surf4 presets`)").checked(check_preset)) \
  X(surface, points, std::string, "",                                                                            \
    field("render a PLY or CSV point file with tangent frames (from `surf4 sample`) instead of sampling"))      \
  X(surface, g, std::string, "",                                                                                 \
    field("the map as one complex equation G(u, v) = 0, u = x + i*y, v = z + i*w, e.g. \"v^2 - u^5 + u\" "        \
          "(F = (Re G, Im G); docs/DESIGN.md §1)"))                                                               \
  /* [sampling] (ignored with points; docs/DESIGN.md §2-§4) */                                                  \
  X(sampling, domain, std::string, "-2,2", field("the box: lo,hi for every axis or x0,x1,y0,y1,z0,z1,w0,w1"))  \
  X(sampling, depth, int, 28,                                                                                    \
    field("KD-tree depth: binary splits from the root (a leaf at 28 has sides 4/2^7 on [-2,2]^4)").within(0, 60)) \
  X(sampling, refine, int, 2, field("refinement steps (each multiplies the points by 4)").within(0, 8))         \
  X(sampling, refine_keep, bool, false, field("also keep P_i in P_(i+1), as the paper's text says"))           \
  X(sampling, projector, ProjectorKind, ProjectorKind::Newton,                                                   \
    field("projection onto F = 0: newton (Gauss-Newton) or paper (eq. 1)"))                                     \
  X(sampling, seed, uint64_t, 1, field("random seed of the refinement"))                                         \
  /* [view] (docs/DESIGN.md §5) */                                                                               \
  X(view, angles, SceneAngles, SceneAngles{},                                                                    \
    field("Euler angles th1..th6 in degrees, R = Rxy(th6)Ryz(th5)Rxy(th4)Rzw(th3)Ryz(th2)Rxy(th1)").finite())    \
  X(view, width, int, 1024, field("image width in pixels (the command line's --size WxH)").within(1, 16384).no_option()) \
  X(view, height, int, 1024, field("image height in pixels (the command line's --size WxH)").within(1, 16384).no_option()) \
  X(view, scale, std::optional<double>, std::nullopt,                                                            \
    field("zoom gamma (1: the screen square [-2.2,2.2]^2 fills the image); default: fit to the points").positive()) \
  X(view, center, std::optional<ScenePoint4>, std::nullopt, field("view centre c = x,y,z,w; default: fit to the points").finite()) \
  /* [light]: I = Ia + Is*fs*fb (docs/DESIGN.md §6) */                                                          \
  X(light, ambient, double, 0.15, field("Ia, the ambient term").finite())                                        \
  X(light, specular, double, 2.0, field("ks, the exponent of Is = (1 - cos^2 a1 cos^2 a2)^ks").at_least(0))      \
  X(light, silhouette, double, 2.0, field("ki of fs = min(1, ki |det[v1 v2 r1 r2]|)").at_least(0))               \
  X(light, boundary, double, 2.0, field("kb of fb = min(1, kb D(p))").at_least(0))                                \
  X(light, boundary_distance, BoundaryMode, BoundaryMode::Embree,                                                \
    field("D(p): embree (distance to S on the facets of the domain), box (the paper's 2.1 - max|p_i|), or off")) \
  /* [colour]: T = g(t) (docs/DESIGN.md §7) */                                                                  \
  X(colour, transfer, std::string, "atan2(y, x)",                                                                \
    field("t, any expression in x y z w, e.g. atan2(y,x) or sqrt(x^2+y^2)").checked(check_transfer))            \
  X(colour, colormap, std::string, "twilight", field("g, the colormap").named(colormap_choices).checked(check_colormap)) \
  X(colour, range, std::optional<SceneRange>, std::nullopt,                                                      \
    field("lo,hi of t mapped onto the colormap; default: min,max over the points").finite().checked(check_range)) \
  /* [image]: compositing and output */                                                                          \
  X(image, splat, SplatMode, SplatMode::Surfel,                                                                 \
    field("surfel (each point's tangent disc, an ellipse on the screen: no holes at any size; a sample's "     \
          "points beyond its domain are left out) or point (a square of point_size pixels, the paper's)"))       \
  X(image, surfel_scale, double, kDefaultSurfelScale,                                                            \
    field("surfel footprint: the Gaussian's sigma in units of the point's radius").within(0, kMaxSurfelScale).positive()) \
  X(image, point_size, int, 1, field("point size in pixels (point splats)").within(1, 16))                      \
  X(image, composite, Composite, Composite::Mean,                                                                \
    field("mean (weighted average of the sheets at a pixel, order-independent), over (last point wins), "       \
          "add (summed, tone-mapped), max"))                                                                     \
  X(image, background, SceneRgba, (SceneRgba{0.0, 0.0, 0.0, 1.0}),                                              \
    field("background r,g,b[,a], each").within(0, 1).items_at_least(3))                                       \
  X(image, exposure, double, 0.0, field("add's tone map 1 - exp(-k sum): k (0 = automatic)").at_least(0))        \
  X(image, backend, Backend, Backend::Raster, field("raster (the CPU splatter) or gl"))                           \
  X(image, threads, int, 0, field("worker threads (0 = all cores)").at_least(0))                                \
  X(image, domain_colouring, std::string, "",                                                                    \
    field("colour by a complex value w(u, v) instead of transfer and range, e.g. \"v\": hue from arg w on the "   \
          "(cyclic) colormap, lightness bands of log2|w| (the enhanced phase portrait)").checked(check_domain_colouring)) \
  X(image, domain_steps, int, 0, field("domain colouring: argument steps per turn (0: none)").within(0, 64))    \
  X(image, colorbar, bool, false, field("draw the colour bar: the colormap over the range, labelled with t"))   \
  X(image, axes, bool, false, field("draw the 4-D axes gizmo: the unit axes x y z w under the view, bottom left")) \
  X(image, surfel_lod, bool, true,                                                                               \
    field("surfels: thin the points to what the image shows before drawing, one per occupied 4-D cell (cells "  \
          "of about 2.4 points, at least half a pixel wide): fewer footprints, the same picture (docs/DESIGN.md §5); " \
          "false draws every point"))
// clang-format on
