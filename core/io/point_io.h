// Point-set files: PLY (binary little-endian; ASCII read too) and CSV, chosen by extension,
// written through an AtomicFile (core/os/atomic_file.h).
#pragma once

#include <string>

#include "core/util/error.h"
#include "core/geom/point_set.h"

namespace surf4 {

// Anything wrong with a point file: unreadable or unwritable path, unknown extension, bad
// header, wrong counts, truncation. what() names the file and the problem.
// A Usage error: the file is the user's input (the machine failing to write one is an
// OutputFileError).
class PointFileError : public Error {
 public:
  explicit PointFileError(const std::string& what) : Error(ErrorCategory::Usage, what) {}
};

// Property / column names. Coordinates: x y z w for dim <= 4, x1..xn above; tangent k
// (1-based) of coordinate a: "t" + k + name(a) for dim <= 4 (t1x ... t2w), "t{k}_{i}" above.
std::string coordinate_name(int dim, int axis);
std::string tangent_name(int dim, int k, int axis);

// Writes `points` to `path`; the format follows the extension (.ply or .csv, any case).
//  - PLY: binary little-endian, one `vertex` element with float properties in PointSet
//    order (coordinates, then tangent 1, then tangent 2, ...), so point-cloud viewers show
//    x y z. Comments: "surf4 <version>", then `comment` (e.g. the command line; newlines
//    become spaces) when not empty, then "surf4 leaf_diagonal <%.17g>" so it reads back.
//  - CSV: a header line (x,y,z,w,t1x,...,t2w for surfaces in R4), then one line per point,
//    each float in its shortest form that reads back to the same float (<= 9 digits).
// Nothing is left at `path` unless the whole file was written; an existing file there is
// replaced only on success. Throws PointFileError for a bad name or point set, and
// OutputFileError (with the path and strerror) when the file cannot be written.
void write_points(const PointSet& points, const std::string& path, const std::string& comment = "");

// Reads a PLY or CSV point file (by extension).
//  - surf4's own PLY files read back bit for bit (data and leaf_diagonal).
//  - Other PLY files: format binary_little_endian or ascii 1.0 (big-endian is rejected),
//    any number of elements and comments; the `vertex` element must hold the coordinate
//    properties x y [z [w]] (or x1..xn), of any numeric scalar type; double values are
//    rounded to float. Extra vertex properties (colours, normals, lists) are ignored.
//  - dim = the number of coordinate properties found (x y z w -> 4, x y z -> 3).
//  - Tangents: tangent_dim = the number of complete tangent vectors t1.., t2.. present.
//    A file without tangent properties gives tangent_dim = 0 (positions only): frames are
//    never invented, so a renderer that needs them must check tangent_dim and say so. A
//    partial tangent vector (t1x without t1y, ...) is an error.
//  - CSV: the first line names the columns (same names, any order, surrounding spaces
//    ignored); leaf_diagonal is not stored in CSV and reads back as 0.
// Throws PointFileError naming the file and what is wrong (bad magic, unknown format or
// type, missing properties, declared counts that the data does not hold, malformed
// numbers, trailing garbage). Never reads out of bounds on corrupt input.
PointSet read_points(const std::string& path);

}  // namespace surf4
