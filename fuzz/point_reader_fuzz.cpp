// libFuzzer target for the point-file readers: the bytes become a .ply and a .csv file and
// go to surf4::read_points. A rejection must be a PointFileError; an accepted set must be
// well formed (its shape within what the readers can produce, its data a whole number of
// points), and must survive write_points to PLY and read_points again bit for bit.
#include <cstdint>
#include <cstring>
#include <string_view>

#include "core/io/point_io.h"
#include "fuzz/fuzz_temp_file.h"

namespace {

constexpr const char* kTarget = "point_reader_fuzz";
using surf4_fuzz::fail;

surf4_fuzz::TempDir& temp() {
  static surf4_fuzz::TempDir dir;
  return dir;
}

void check_shape(const surf4::PointSet& ps) {
  // Coordinates are x y [z [w]] or x1..xn with n <= 64 (point_io.cpp's map_names).
  if (ps.dim < 2 || ps.dim > 64) fail(kTarget, "accepted a point set of impossible dimension");
  if (ps.tangent_dim < 0) fail(kTarget, "accepted a point set with a negative tangent count");
  if (ps.stride() == 0 || ps.data.size() % ps.stride() != 0)
    fail(kTarget, "accepted data that is not a whole number of points");
  if (!ps.positions64.empty()) fail(kTarget, "a file reader filled the double positions");
}

// What surf4 writes, it reads back unchanged: data bits, shape and leaf_diagonal.
void check_round_trip(const surf4::PointSet& ps) {
  const std::string path = temp().path("round_trip.ply");
  surf4::write_points(ps, path, "fuzz");
  const surf4::PointSet back = surf4::read_points(path);
  if (back.dim != ps.dim || back.tangent_dim != ps.tangent_dim) fail(kTarget, "PLY round trip changed the shape");
  if (back.data.size() != ps.data.size() ||
      (!ps.data.empty() && std::memcmp(back.data.data(), ps.data.data(), ps.data.size() * sizeof(float)) != 0))
    fail(kTarget, "PLY round trip changed the data");
  const bool both_nan = back.leaf_diagonal != back.leaf_diagonal && ps.leaf_diagonal != ps.leaf_diagonal;
  if (!(back.leaf_diagonal == ps.leaf_diagonal || both_nan)) fail(kTarget, "PLY round trip changed leaf_diagonal");
}

void read_one(const char* name, std::string_view bytes) {
  const std::string path = temp().write(name, bytes);
  surf4::PointSet ps;
  try {
    ps = surf4::read_points(path);
  } catch (const surf4::PointFileError& e) {
    // The message names the file (every caller prints it as is).
    if (std::string_view(e.what()).substr(0, path.size()) != path) fail(kTarget, "error message without the path");
    return;
  }
  check_shape(ps);
  check_round_trip(ps);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  // Any other exception (std::bad_alloc, std::out_of_range, ...) escapes and libFuzzer
  // reports it as a crash: the readers promise PointFileError and nothing else.
  read_one("input.ply", bytes);
  read_one("input.csv", bytes);
  return 0;
}
