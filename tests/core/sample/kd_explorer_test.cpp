// The explorer's geometry: the leaf centres the seeds start from are those of the leaves'
// boxes bit for bit, on a domain whose sides are not powers of two and for leaves on its faces.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "core/expr/compile.h"
#include "core/sample/kd_explorer.h"

namespace surf4 {
namespace {

TEST(KdExplorer, CellCentresAreThoseOfCellBox) {
  // A 3-sphere of radius 1.2 in a box it crosses: leaves lie on every face of the domain.
  const Tape F = compile_map("x^2 + y^2 + z^2 + w^2 - 1.44");
  Box domain;
  domain.dim = 4;
  const double lo[4] = {-1.3, -1.0 / 3.0, -0.7, -1.1}, hi[4] = {1.1, 1.7, 0.9, 1.3};
  for (int i = 0; i < 4; ++i) domain.lo[i] = lo[i], domain.hi[i] = hi[i];
  const int depth = 13;
  KdExplorer explorer(F, domain, depth, 1u << 24);
  const ExploreResult ex = explorer.run(false);
  ASSERT_GT(ex.leaves.size(), 1000u);

  std::vector<std::vector<double>> centre(4, std::vector<double>(ex.leaves.size()));
  double* out[kMaxDim] = {centre[0].data(), centre[1].data(), centre[2].data(), centre[3].data()};
  explorer.cell_centres(ex.leaves.data(), static_cast<int>(ex.leaves.size()), out);

  bool on_hi_face = false;
  for (size_t l = 0; l < ex.leaves.size(); ++l) {
    const Box b = explorer.cell_box(ex.leaves[l]);
    for (int i = 0; i < 4; ++i) {
      const double want = 0.5 * (b.lo[i] + b.hi[i]);
      ASSERT_EQ(std::memcmp(&want, &centre[i][l], sizeof want), 0) << "leaf " << l << " axis " << i;
      on_hi_face = on_hi_face || b.hi[i] == domain.hi[i];
    }
  }
  EXPECT_TRUE(on_hi_face);  // the k + 1 == cells branch was taken
}

}  // namespace
}  // namespace surf4
