// Nearest-segment queries in R3 over fixed sets of short segments, answered by Embree's
// BVH point queries. This is the one place that knows Embree: no RTC type leaves its .cpp.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace surf4 {

// A segment from a to b in R3; a == b is a point.
struct Segment3 {
  float a[3], b[3];
};

// Squared distance from q to the segment, in float, the same arithmetic the queries use.
float squared_distance(const Segment3& s, const float q[3]);

// Several independent sets of segments (one Embree scene each, all in one Embree device),
// built once and then queried from any number of threads at the same time.
// Owns the device and the scenes (released in the destructor); movable, not copyable.
class NearestPointIndex {
 public:
  NearestPointIndex();  // no sets
  // Builds (commits) one BVH per set. Empty sets are allowed and never match. Throws
  // std::runtime_error when Embree fails (device creation, out of memory).
  explicit NearestPointIndex(std::vector<std::vector<Segment3>> sets);
  ~NearestPointIndex();
  NearestPointIndex(NearestPointIndex&&) noexcept;
  NearestPointIndex& operator=(NearestPointIndex&&) noexcept;
  NearestPointIndex(const NearestPointIndex&) = delete;
  NearestPointIndex& operator=(const NearestPointIndex&) = delete;

  int set_count() const;
  std::size_t size(int set) const;
  const Segment3& segment(int set, std::size_t index) const;

  // The nearest segment of `set` to q, searched only strictly inside the current best:
  // on entry d2 is the squared radius to search (infinity for no limit); on return, when
  // a segment with squared distance < d2 exists, d2 and index describe the nearest one
  // and the result is true; otherwise both are unchanged and the result is false.
  struct Nearest {
    float d2;
    uint32_t index;
  };
  bool nearest(int set, const float q[3], Nearest& best) const;

  // Appends to `out` the index of every segment of `set` whose squared distance to q is
  // <= d2 (in no particular order).
  void gather(int set, const float q[3], float d2, std::vector<uint32_t>& out) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Starts loading Embree (which the first index needs) on a background thread, so that a command
// that will build an index can sample meanwhile. Errors are left to the first index to report.
void preload_nearest_point_index();

}  // namespace surf4
