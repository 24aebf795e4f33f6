// The zero set does not depend on how F is written: its components swapped, negated or mixed
// by an invertible 2x2 matrix, or its variables permuted together with the domain, give the
// same sample: the same leaves where the interval test is provably the same, and point sets
// within two leaf diagonals of each other (symmetric Hausdorff distance) — for both projectors,
// with and without the certificate.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <regex>
#include <string>
#include <vector>

#include "core/expr/compile.h"
#include "core/expr/presets.h"
#include "core/sample/nearest_grid.h"
#include "core/sample/sampler.h"

namespace surf4 {
namespace {

// "F1, F2" -> {"F1", "F2"}, split at the commas outside parentheses.
std::vector<std::string> components(const std::string& map) {
  std::vector<std::string> out(1);
  int depth = 0;
  for (char c : map) {
    if (c == '(') ++depth;
    if (c == ')') --depth;
    if (c == ',' && depth == 0) {
      out.emplace_back();
      continue;
    }
    out.back() += c;
  }
  return out;
}

// The map with its variables renamed by `perm`: variable i becomes variable perm[i].
std::string permute_vars(const std::string& map, const std::array<int, 4>& perm) {
  static const char* names[] = {"x", "y", "z", "w"};
  static const char* marks[] = {"@0", "@1", "@2", "@3"};
  std::string s = map;
  for (int i = 0; i < 4; ++i) s = std::regex_replace(s, std::regex(std::string("\\b") + names[i] + "\\b"), marks[perm[i]]);
  for (int i = 0; i < 4; ++i) s = std::regex_replace(s, std::regex(marks[i]), names[i]);
  return s;
}

struct Variant {
  std::string name, map;
  bool same_leaves;          // the interval test is exactly the base map's
  std::array<int, 4> perm;   // variable i of the base is variable perm[i] here
};

std::vector<Variant> variants_of(const std::string& map) {
  const std::vector<std::string> c = components(map);
  const std::string a = "(" + c[0] + ")", b = "(" + c[1] + ")";
  const std::array<int, 4> id{0, 1, 2, 3};
  return {
      {"swapped", b + ", " + a, true, id},
      {"first negated", "-" + a + ", " + b, true, id},
      {"both negated and swapped", "-" + b + ", -" + a, true, id},
      {"sum and difference", a + " + " + b + ", " + a + " - " + b, false, id},
      {"mixed by [[2, -1], [0.5, 3]]", "2*" + a + " - " + b + ", 0.5*" + a + " + 3*" + b, false, id},
      {"variables permuted (x z w y)", permute_vars(map, {0, 2, 3, 1}), false, {0, 2, 3, 1}},
      {"variables reversed, components swapped", permute_vars(b + ", " + a, {3, 2, 1, 0}), false, {3, 2, 1, 0}},
  };
}

// Largest distance from a point of `from` (its coordinates taken through `perm`) to the
// nearest point of `to`.
double directed_hausdorff(const PointSet& from, const std::array<int, 4>& perm, const PointSet& to) {
  NearestGrid grid(to.data.data(), to.size(), to.stride());
  std::vector<float> q(from.size() * 4);
  for (size_t i = 0; i < from.size(); ++i)
    for (int j = 0; j < 4; ++j) q[i * 4 + j] = from.point(i)[perm[j]];
  const std::vector<float> d = grid.nearest_distances(q.data(), from.size(), 4);
  return d.empty() ? 0.0 : *std::max_element(d.begin(), d.end());
}

struct Mode {
  ProjectorKind projector;
  bool certify;
  const char* name;
};

void expect_same_zero_set(const std::string& label, const std::string& map, const Box& domain, int depth,
                          int refine) {
  for (Mode mode : {Mode{ProjectorKind::Newton, false, "newton"}, Mode{ProjectorKind::Newton, true, "newton, certify"},
                    Mode{ProjectorKind::Paper, false, "paper"}}) {
    SampleOptions o;
    o.depth = depth;
    o.refine = refine;
    o.projector = mode.projector;
    o.certify = mode.certify;
    SampleStats base_stats;
    const PointSet base = sample(compile_map(map), domain, o, &base_stats);
    ASSERT_GT(base.size(), 0u) << label << " (" << mode.name << ")";
    // Every kept box meets S, and its centre projects to a point near S's part in the box
    // (Newton lands close to the nearest point, within half a diagonal), so a point of one
    // sample is within about a leaf diagonal of the other's: two diagonals leave room for a
    // projection that lands off-centre, and a lost sheet or component is still many
    // diagonals away.
    const double bound = 2 * base.leaf_diagonal;
    for (const Variant& v : variants_of(map)) {
      SCOPED_TRACE(label + ", " + v.name + " (" + mode.name + "): " + v.map);
      Box d = domain;
      for (int j = 0; j < 4; ++j) d.lo[v.perm[j]] = domain.lo[j], d.hi[v.perm[j]] = domain.hi[j];
      SampleStats st;
      const PointSet other = sample(compile_map(v.map), d, o, &st);
      ASSERT_GT(other.size(), 0u) << "the surface vanished";
      if (v.same_leaves) {
        // The interval test is exactly the same; the projections differ only in rounding
        // (f0^2 + f1^2 summed in another order), which may flip a marginal point or two.
        EXPECT_EQ(st.leaves, base_stats.leaves);
        EXPECT_NEAR(static_cast<double>(st.points), static_cast<double>(base_stats.points),
                    0.02 * static_cast<double>(base_stats.points) + 2);
      } else if (v.perm == std::array<int, 4>{0, 1, 2, 3}) {
        // A mix of the components has a wider enclosure: every base leaf survives, maybe more.
        EXPECT_GE(st.leaves, base_stats.leaves);
      }
      // other's coordinate perm[j] is base's coordinate j.
      EXPECT_LE(directed_hausdorff(other, v.perm, base), bound);
      std::array<int, 4> inv{};
      for (int j = 0; j < 4; ++j) inv[v.perm[j]] = j;
      EXPECT_LE(directed_hausdorff(base, inv, other), bound);
    }
  }
}

TEST(SamplerMetamorphic, PlaneWrittenAnyWay) {
  // The x = y = 0 plane: the simplest surface, lost once when written "y, x".
  expect_same_zero_set("plane", "x, y", Box::cube(4, -2, 2), 16, 0);
  expect_same_zero_set("shifted plane", "1 - x, y + 0.5", Box::cube(4, -2, 2), 16, 1);
}

TEST(SamplerMetamorphic, PresetsWrittenAnyWay) {
  // Shallow trees (the sign bug lost preset a at depth 0 to 2) and a refined one.
  for (int depth : {0, 1, 2}) expect_same_zero_set("preset a, depth " + std::to_string(depth), std::string(find_preset("a")->map), Box::cube(4, -2, 2), depth, 2);
  for (const char* name : {"a", "c", "d", "e", "b"})
    expect_same_zero_set(std::string("preset ") + name, std::string(find_preset(name)->map), Box::cube(4, -2, 2), 16, 1);
}

TEST(SamplerMetamorphic, OffCentreDomain) {
  // A domain that is not a cube centred at 0, so a permuted domain is really another box.
  Box d;
  d.dim = 4;
  const double lo[4] = {-1.5, -2, -1, -2.5}, hi[4] = {2.5, 1.75, 2, 1.5};
  for (int j = 0; j < 4; ++j) d.lo[j] = lo[j], d.hi[j] = hi[j];
  expect_same_zero_set("preset c, off-centre box", std::string(find_preset("c")->map), d, 16, 1);
}

}  // namespace
}  // namespace surf4
