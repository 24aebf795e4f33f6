// The surfels' level of detail (docs/DESIGN.md §5, "Level of detail"): a point set thinned to
// what an image of a known pixel size can show, one point per occupied cell of a 4-D grid.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/geom/bulk_vector.h"
#include "core/render/splat_points.h"
#include "core/view/view.h"

namespace surf4 {

// The grid's cell side (lod_cell_side): where the sample's occupied cells hold this many points
// on average, but at least kLodMinCellPixels pixels of the image and at most 8 times that
// (measured, bench/RESULTS.md, "Surfel level of detail").
inline constexpr double kLodPointsPerCell = 2.4;
inline constexpr double kLodMinCellPixels = 0.5;
// The kept points' least footprint factor (thin_surfels): a kept point's radius is its
// area-share radius in the kept set (the k-NN estimate of core/render/surfel.h, or for a point
// file's radii √(Σ r²) over its cell) times max(this, 1/√n), n the mean points per occupied cell
// around it, so that with the default surfel scale 3 its σ is that of the points it stands for
// (3 r: the picture stays as sharp) unless that is below 3 × this × its kept radius. The kept
// set is more regular than the random sample, which needs σ = 3 r to close its gaps.
inline constexpr double kLodFootprint = 0.65;

// World units per pixel of an orthographic view: 1 / (γ·min(W, H)/(2·kScreenHalfExtent)).
double world_per_pixel(const View& view);

// The cell side for images whose pixels are `pixel` world units: the points' occupancy is
// counted at kLodMinCellPixels·pixel and 2, 4 and 8 times that (one pass over a quarter of the
// blocks of 8^4 cells, chosen by a hash of the block; the grids nest), and
// the side where the mean points per occupied cell reaches kLodPointsPerCell is interpolated
// (log-log) between them; kLodMinCellPixels·pixel where the points are denser than that already,
// 8 times it where they are sparser still. It depends on the point set only as a whole (not on
// the order of its points) and on the pixel size; not on the view's rotation. `per_cell`
// overrides kLodPointsPerCell.
double lod_cell_side(const SplatPoints& points, double pixel, double per_cell = kLodPointsPerCell);

// The points kept by a grid of cells of side `side` in R4 (cells [k·side, (k+1)·side) on each
// axis, anchored at the origin): per occupied cell the point nearest the cell's centre, ties by a
// hash of its coordinates' bits; points with a non-finite coordinate are dropped. Only the
// positions (and radii, where the set has them) are read, so a set of positions alone will do.
// Returns their indices in increasing order. The kept set does not depend on the order of the
// points nor on the thread count (two points at one position are interchangeable: either may be
// the one kept). When the points span more than 65 534 cells on
// an axis the side doubles until they fit (a point file far from the origin). Parallel (oneTBB).
std::vector<uint32_t> lod_select(const SplatPoints& points, double side);

// The kept points of lod_select as a new point set (a new id, so every backend's caches are
// made again), in their order in `points`, with their footprint factors (kLodFootprint above;
// `footprint` overrides it): as SplatPoints::radius_scale (the backends' estimate of the kept
// set's radii times it) or, for points with radii, as the radii √(Σ r²) of each cell times it.
// Both backends draw the result like any point set.
SplatPoints thin_surfels(const SplatPoints& points, double side, double footprint = kLodFootprint);

// thin_surfels in two halves, for a caller that makes the kept set's planes itself (from the point
// records, so that the frames, t and D planes are made for the kept points only,
// pipeline/scene_render.h): lod_selection reads `positions`' positions (and radii) only and
// returns the kept indices with what their footprints need; set_lod_footprints gives the kept
// set (`kept_set`, made of those points in that order) the footprint factors thin_surfels gives.
struct LodSelection {
  BulkVector<uint32_t> kept;  // lod_select's indices
  BulkVector<float> counts;   // per kept point: the mean points per occupied cell around it
  BulkVector<float> merged;   // with radii: √(Σ r²) over its cell
};
LodSelection lod_selection(const SplatPoints& positions, double side);
void set_lod_footprints(SplatPoints& kept_set, const LodSelection& selection, bool own_radii,
                        double footprint = kLodFootprint);

}  // namespace surf4
