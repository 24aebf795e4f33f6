// A vector of per-point values on huge pages whose resize leaves new elements uninitialised:
// for arrays that are written in full, in parallel, right after they are made (the transfer
// values, the boundary distances). A std::vector<float>(n) of 1.7 M points zero-fills its
// 1 700 fresh 4 KiB pages on one thread, which on a VM costs tens of milliseconds before the
// real work starts.
#pragma once

#include <vector>

#include "core/geom/bulk_allocator.h"

namespace surf4 {

template <typename T>
using BulkVector = std::vector<T, BulkAllocator<T>>;

}  // namespace surf4
