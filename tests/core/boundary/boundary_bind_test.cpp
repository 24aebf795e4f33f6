// Tests of bind_variable (core/expr/bind.h): the bound tape evaluates, in every mode, to
// exactly what the original gives with the value inserted; its slots are renumbered right.
#include "core/expr/bind.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include "core/eval/gradient_evaluator.h"
#include "core/eval/interval_evaluator.h"
#include "core/eval/point_evaluator.h"
#include "core/expr/compile.h"
#include "core/expr/presets.h"

namespace surf4 {
namespace {

std::vector<double> insert(const std::vector<double>& x, int var, double value) {
  std::vector<double> full = x;
  full.insert(full.begin() + var, value);
  return full;
}

TEST(BindVariable, SlotsAreRenumbered) {
  const Tape F = compile_map("x*y - z + 0.5, sin(w) + x");
  for (int var = 0; var < 4; ++var) {
    const Tape B = bind_variable(F, var, 1.25);
    EXPECT_EQ(B.num_vars, 3);
    EXPECT_EQ(B.var_names.size(), 3u);
    EXPECT_EQ(std::find(B.var_names.begin(), B.var_names.end(), F.var_names[var]), B.var_names.end());
    EXPECT_EQ(B.constants.size(), F.constants.size() + 1);
    EXPECT_EQ(B.constants.back().value, 1.25);
    EXPECT_EQ(B.constants.back().lo, 1.25);
    EXPECT_EQ(B.constants.back().hi, 1.25);
    EXPECT_EQ(B.first_clause_slot(), F.first_clause_slot());
    ASSERT_EQ(B.clauses.size(), F.clauses.size());
    for (std::size_t i = 0; i < B.clauses.size(); ++i) {
      EXPECT_EQ(B.clauses[i].out, F.clauses[i].out);
      EXPECT_LT(B.clauses[i].a, B.clauses[i].out);
      EXPECT_LT(B.clauses[i].b, B.clauses[i].out);
    }
  }
}

TEST(BindVariable, EveryPresetEveryVariableBitForBit) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-2, 2);
  for (const Preset& p : presets()) {
    const Tape F = compile_map(p.map);
    for (int var = 0; var < 4; ++var) {
      const double value = var % 2 ? 2.0 : u(rng);
      const Tape B = bind_variable(F, var, value);
      PointEvaluator<double> pf(F), pb(B);
      GradientEvaluator<double> gf(F), gb(B);
      IntervalEvaluator inf(F), inb(B);
      for (int trial = 0; trial < 50; ++trial) {
        const std::vector<double> x = {u(rng), u(rng), u(rng)};
        const std::vector<double> full = insert(x, var, value);
        double of[2], ob[2];
        pf.eval(full.data(), of);
        pb.eval(x.data(), ob);
        ASSERT_EQ(std::memcmp(of, ob, sizeof of), 0) << p.name << " var " << var;
        double vf[2], jf[8], vb[2], jb[6];
        gf.eval(full.data(), vf, jf);
        gb.eval(x.data(), vb, jb);
        ASSERT_EQ(std::memcmp(vf, vb, sizeof vf), 0) << p.name << " var " << var;
        // The bound tape's Jacobian is the original's without the bound column.
        for (int k = 0; k < 2; ++k)
          for (int j = 0, jj = 0; j < 4; ++j) {
            if (j != var) {
              ASSERT_EQ(jf[k * 4 + j], jb[k * 3 + jj]) << p.name << " var " << var;
              ++jj;
            }
          }
        Interval box[4], bbox[3], rf[2], rb[2];
        for (int j = 0, k = 0; j < 4; ++j) {
          if (j == var) {
            box[j] = Interval(value);
          } else {
            const double w = 0.1 * (trial % 5);
            box[j] = Interval(x[k] - w, x[k] + w);
            bbox[k] = box[j];
            ++k;
          }
        }
        inf.eval(box, rf);
        inb.eval(bbox, rb);
        for (int k = 0; k < 2; ++k) {
          ASSERT_EQ(rf[k].lo, rb[k].lo) << p.name << " var " << var;
          ASSERT_EQ(rf[k].hi, rb[k].hi) << p.name << " var " << var;
        }
      }
    }
  }
}

TEST(BindVariable, OutputsThatAreVariables) {
  // The outputs are the variable slots themselves: binding must renumber outputs too.
  const Tape F = compile_map("x, w", 4);
  const Tape B = bind_variable(F, 0, -2.0);
  PointEvaluator<double> pb(B);
  const double x[3] = {0.5, 0.25, 0.125};
  double out[2];
  pb.eval(x, out);
  EXPECT_EQ(out[0], -2.0);
  EXPECT_EQ(out[1], 0.125);
  // Binding twice: a map on R2.
  const Tape BB = bind_variable(B, 2, 7.0);
  EXPECT_EQ(BB.num_vars, 2);
  PointEvaluator<double> pbb(BB);
  pbb.eval(x, out);
  EXPECT_EQ(out[0], -2.0);
  EXPECT_EQ(out[1], 7.0);
}

TEST(BindVariable, RejectsBadArguments) {
  const Tape F = compile_map("x - y, z - w");
  EXPECT_THROW(bind_variable(F, -1, 0.0), std::invalid_argument);
  EXPECT_THROW(bind_variable(F, 4, 0.0), std::invalid_argument);
  EXPECT_THROW(bind_variable(F, 0, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(bind_variable(F, 0, std::nan("")), std::invalid_argument);
}

}  // namespace
}  // namespace surf4
