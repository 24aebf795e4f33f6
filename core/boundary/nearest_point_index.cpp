// Embree behind NearestPointIndex: segments as user geometry (bounds callback only, no ray
// tracing), one scene per set, rtcPointQuery callbacks that shrink the radius or collect.
// Embree's functions come from detail::embree_api(), loaded when the first index is built.
#include "core/boundary/nearest_point_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "core/boundary/detail/embree_api.h"

namespace surf4 {

float squared_distance(const Segment3& s, const float q[3]) {
  const float d[3] = {s.b[0] - s.a[0], s.b[1] - s.a[1], s.b[2] - s.a[2]};
  const float v[3] = {q[0] - s.a[0], q[1] - s.a[1], q[2] - s.a[2]};
  const float dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
  float t = 0.0f;
  if (dd > 0.0f) t = std::clamp((v[0] * d[0] + v[1] * d[1] + v[2] * d[2]) / dd, 0.0f, 1.0f);
  const float e[3] = {v[0] - t * d[0], v[1] - t * d[1], v[2] - t * d[2]};
  return e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
}

namespace {

const char* error_name(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
    default: return "unknown error";
  }
}

void check(const detail::EmbreeApi& rtc, RTCDevice device, const char* what) {
  const RTCError e = rtc.rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) throw std::runtime_error(std::string("Embree: ") + what + ": " + error_name(e));
}

void segment_bounds(const RTCBoundsFunctionArguments* args) {
  const Segment3& s = static_cast<const Segment3*>(args->geometryUserPtr)[args->primID];
  RTCBounds* b = args->bounds_o;
  b->lower_x = std::min(s.a[0], s.b[0]);
  b->lower_y = std::min(s.a[1], s.b[1]);
  b->lower_z = std::min(s.a[2], s.b[2]);
  b->upper_x = std::max(s.a[0], s.b[0]);
  b->upper_y = std::max(s.a[1], s.b[1]);
  b->upper_z = std::max(s.a[2], s.b[2]);
}

// Never called (nothing traces rays), but Embree wants user geometry to have them.
void no_intersect(const RTCIntersectFunctionNArguments*) {}
void no_occluded(const RTCOccludedFunctionNArguments*) {}

// The Embree radius for a squared distance, a little larger: Embree's float box-distance
// test must not cull a box holding a segment just inside the best distance because of
// rounding (the callback itself compares exact squared distances).
float search_radius(float d2) { return std::sqrt(d2) * (1.0f + 0x1p-16f); }

struct QueryState {
  const Segment3* segments;
  float d2;
  uint32_t index;
  bool found;
};

// Called for every primitive in a BVH leaf that the query sphere reaches. Shrinking the
// radius to the best distance so far is what makes this a nearest-neighbour search.
bool closest_segment(RTCPointQueryFunctionArguments* args) {
  auto* st = static_cast<QueryState*>(args->userPtr);
  const float q[3] = {args->query->x, args->query->y, args->query->z};
  const float d2 = squared_distance(st->segments[args->primID], q);
  if (!(d2 < st->d2)) return false;
  st->d2 = d2;
  st->index = args->primID;
  st->found = true;
  args->query->radius = search_radius(d2);
  return true;
}

struct GatherState {
  const Segment3* segments;
  float d2;
  std::vector<uint32_t>* out;
};

// Collects instead of shrinking: every primitive within the fixed radius.
bool collect_segment(RTCPointQueryFunctionArguments* args) {
  auto* st = static_cast<GatherState*>(args->userPtr);
  const float q[3] = {args->query->x, args->query->y, args->query->z};
  if (squared_distance(st->segments[args->primID], q) <= st->d2) st->out->push_back(args->primID);
  return false;
}

}  // namespace

struct NearestPointIndex::Impl {
  struct Set {
    std::vector<Segment3> segments;
    RTCScene scene = nullptr;
  };
  const detail::EmbreeApi* rtc = nullptr;  // loaded with the device
  RTCDevice device = nullptr;
  std::vector<Set> sets;

  Impl() = default;
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;
  ~Impl() {
    for (Set& s : sets)
      if (s.scene) rtc->rtcReleaseScene(s.scene);
    if (device) rtc->rtcReleaseDevice(device);
  }
};

NearestPointIndex::NearestPointIndex() : impl_(std::make_unique<Impl>()) {}

NearestPointIndex::NearestPointIndex(std::vector<std::vector<Segment3>> sets) : impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  im.sets.resize(sets.size());
  for (std::size_t i = 0; i < sets.size(); ++i) im.sets[i].segments = std::move(sets[i]);
  const bool any = std::any_of(im.sets.begin(), im.sets.end(), [](const Impl::Set& s) { return !s.segments.empty(); });
  if (!any) return;  // nothing to index: no device needed
  im.rtc = &detail::embree_api();
  const detail::EmbreeApi& rtc = *im.rtc;
  im.device = rtc.rtcNewDevice(nullptr);
  if (!im.device)
    throw std::runtime_error(std::string("Embree: cannot create a device: ") + error_name(rtc.rtcGetDeviceError(nullptr)));
  for (Impl::Set& s : im.sets) {
    if (s.segments.empty()) continue;
    if (s.segments.size() > std::numeric_limits<unsigned>::max()) throw std::runtime_error("Embree: too many segments in one set");
    s.scene = rtc.rtcNewScene(im.device);
    check(rtc, im.device, "rtcNewScene");
    // Built once, queried millions of times: spend on quality.
    rtc.rtcSetSceneBuildQuality(s.scene, RTC_BUILD_QUALITY_HIGH);
    RTCGeometry g = rtc.rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_USER);
    check(rtc, im.device, "rtcNewGeometry");
    rtc.rtcSetGeometryUserPrimitiveCount(g, static_cast<unsigned>(s.segments.size()));
    rtc.rtcSetGeometryUserData(g, s.segments.data());
    rtc.rtcSetGeometryBoundsFunction(g, segment_bounds, nullptr);
    rtc.rtcSetGeometryIntersectFunction(g, no_intersect);
    rtc.rtcSetGeometryOccludedFunction(g, no_occluded);
    rtc.rtcCommitGeometry(g);
    rtc.rtcAttachGeometry(s.scene, g);
    rtc.rtcReleaseGeometry(g);  // the scene holds it now
    rtc.rtcCommitScene(s.scene);
    check(rtc, im.device, "building the BVH");
  }
}

void preload_nearest_point_index() { detail::preload_embree_api(); }

NearestPointIndex::~NearestPointIndex() = default;
NearestPointIndex::NearestPointIndex(NearestPointIndex&&) noexcept = default;
NearestPointIndex& NearestPointIndex::operator=(NearestPointIndex&&) noexcept = default;

// A moved-from index has no Impl and behaves as an index with no sets.
int NearestPointIndex::set_count() const { return impl_ ? static_cast<int>(impl_->sets.size()) : 0; }
std::size_t NearestPointIndex::size(int set) const {
  return impl_ ? impl_->sets.at(static_cast<std::size_t>(set)).segments.size() : 0;
}
const Segment3& NearestPointIndex::segment(int set, std::size_t index) const {
  return impl_->sets[static_cast<std::size_t>(set)].segments[index];
}

bool NearestPointIndex::nearest(int set, const float q[3], Nearest& best) const {
  if (!impl_) return false;
  const Impl::Set& s = impl_->sets[static_cast<std::size_t>(set)];
  if (!s.scene || !(best.d2 > 0.0f)) return false;
  RTCPointQuery query;
  query.x = q[0];
  query.y = q[1];
  query.z = q[2];
  query.time = 0.0f;
  query.radius = search_radius(best.d2);
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  QueryState st{s.segments.data(), best.d2, 0, false};
  impl_->rtc->rtcPointQuery(s.scene, &query, &context, closest_segment, &st);
  if (!st.found) return false;
  best.d2 = st.d2;
  best.index = st.index;
  return true;
}

void NearestPointIndex::gather(int set, const float q[3], float d2, std::vector<uint32_t>& out) const {
  if (!impl_) return;
  const Impl::Set& s = impl_->sets[static_cast<std::size_t>(set)];
  if (!s.scene || !(d2 >= 0.0f)) return;
  RTCPointQuery query;
  query.x = q[0];
  query.y = q[1];
  query.z = q[2];
  query.time = 0.0f;
  query.radius = search_radius(d2);
  RTCPointQueryContext context;
  rtcInitPointQueryContext(&context);
  GatherState st{s.segments.data(), d2, &out};
  impl_->rtc->rtcPointQuery(s.scene, &query, &context, collect_segment, &st);
}

}  // namespace surf4
