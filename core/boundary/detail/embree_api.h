// The Embree functions NearestPointIndex calls, resolved from libembree3.so.3 with dlopen the
// first time an index is built: commands that compute no boundary distance (sample, eval,
// presets, --version, render --boundary-distance box|off) do not load Embree (~3.7 ms of every
// start, bench/RESULTS.md "Process start"). Embree's own header declares every type.
#pragma once

#include <embree3/rtcore.h>

// Each function once: its name, and its type taken from Embree's declaration.
#define SURF4_EMBREE_FUNCTIONS(X)     \
  X(rtcNewDevice)                     \
  X(rtcReleaseDevice)                 \
  X(rtcGetDeviceError)                \
  X(rtcNewScene)                      \
  X(rtcReleaseScene)                  \
  X(rtcSetSceneBuildQuality)          \
  X(rtcCommitScene)                   \
  X(rtcNewGeometry)                   \
  X(rtcReleaseGeometry)               \
  X(rtcCommitGeometry)                \
  X(rtcAttachGeometry)                \
  X(rtcSetGeometryUserPrimitiveCount) \
  X(rtcSetGeometryUserData)           \
  X(rtcSetGeometryBoundsFunction)     \
  X(rtcSetGeometryIntersectFunction)  \
  X(rtcSetGeometryOccludedFunction)   \
  X(rtcPointQuery)

namespace surf4::detail {

struct EmbreeApi {
#define SURF4_EMBREE_MEMBER(name) decltype(&::name) name = nullptr;
  SURF4_EMBREE_FUNCTIONS(SURF4_EMBREE_MEMBER)
#undef SURF4_EMBREE_MEMBER
};

// The library, loaded once (thread-safe) from $SURF4_EMBREE when set, else libembree3.so.3 by
// the loader's search. Throws UsageError (exit status 2) naming the file and dlerror's text
// when it cannot be loaded or lacks a function.
const EmbreeApi& embree_api();

// Starts loading the library on a background thread (once; later calls do nothing), so that a
// command can sample while it loads; embree_api() then waits for it. The thread is joined at
// exit. oneTBB's runtime is started first (core/util/thread_count.h says why).
void preload_embree_api();

}  // namespace surf4::detail
