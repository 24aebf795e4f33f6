// The ITF1788 interval test vectors (the IEEE 1788 test suites of libieeep1788, MPFI, FI_LIB,
// C-XSC and the atan2 suite) for every operation surf4 has, converted by
// tests/core/ops/data/itf1788/convert.py into plain hex-float lines. Each surf4 result must contain
// the expected (binary64-tightest) result: any non-containing result fails the test. A summary
// per operation tells how many ulps each bound lies outside the expected one.
//
// surf4 may be wider than IEEE 1788 on purpose, never narrower: pow with a point integer
// exponent is the integer power (negative bases included, where 1788's pow is empty), sin and
// cos of arguments beyond 2^40 are [-1, 1], and outward rounding costs a few ulps.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "core/ops/interval.h"
#include "core/ops/opcode.h"

namespace surf4 {
namespace {

struct Vector {
  Opcode op;
  int32_t imm = 0;
  Interval a, b, want;
  std::string where;  // file:line
};

bool opcode_by_name(const std::string& s, Opcode& op) {
  for (int k = 0; k < kOpcodeCount; ++k)
    if (name(static_cast<Opcode>(k)) == s) return op = static_cast<Opcode>(k), true;
  return false;
}

// One interval: "empty" or two strtod-readable bounds (hex floats, inf, -inf).
bool read_interval(std::istringstream& in, Interval& v) {
  std::string lo;
  if (!(in >> lo)) return false;
  if (lo == "empty") return v = Interval::make_empty(), true;
  std::string hi;
  if (!(in >> hi)) return false;
  char* end = nullptr;
  v.lo = std::strtod(lo.c_str(), &end);
  if (*end != '\0') return false;
  v.hi = std::strtod(hi.c_str(), &end);
  return *end == '\0';
}

std::vector<Vector> load(const std::string& file) {
  std::vector<Vector> out;
  std::ifstream f(std::string(SURF4_SOURCE_DIR).append("/tests/core/ops/data/itf1788/").append(file));
  EXPECT_TRUE(f.good()) << "cannot read " << file;
  std::string line;
  for (int n = 1; std::getline(f, line); ++n) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream in(line);
    std::string opname, testcase, eq;
    Vector v;
    v.where = file;
    v.where.append(":").append(std::to_string(n));
    bool ok = bool(in >> opname >> testcase) && opcode_by_name(opname, v.op) && read_interval(in, v.a);
    if (ok && arity(v.op) == 2) ok = read_interval(in, v.b);
    if (ok && v.op == Opcode::PowInt) ok = bool(in >> v.imm);
    ok = ok && (in >> eq) && eq == "=" && read_interval(in, v.want);
    EXPECT_TRUE(ok) << "malformed vector at " << v.where << ": " << line;
    if (ok) out.push_back(v);
  }
  return out;
}

// The position of x among the doubles (-0 and +0 the same), so that ulp distances subtract.
int64_t ordinal(double x) {
  const int64_t m = static_cast<int64_t>(std::bit_cast<uint64_t>(std::fabs(x)));
  return x < 0.0 ? -m : m;
}

// Bounds further out than this are loose by design, not by rounding ([-1, 1] for sin of a huge
// argument, the hull of a division by an interval holding 0): counted apart.
constexpr int64_t kLoose = 1 << 20;

struct Tally {
  int vectors = 0, unsound = 0, exact = 0, to_infinity = 0, not_empty = 0, loose = 0;
  std::vector<int64_t> extra;  // ulps outside the expected bound, per finite bound within kLoose
};

std::string show(Interval v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%a, %a]", v.lo, v.hi);
  return v.empty() ? "[empty]" : buf;
}

TEST(IntervalItf1788, EveryResultContainsTheIeee1788Result) {
  std::vector<Vector> all;
  for (const char* file : {"libieeep1788_elem.txt", "mpfi.txt", "fi_lib.txt", "c-xsc.txt", "atan2.txt"}) {
    const std::vector<Vector> v = load(file);
    EXPECT_GT(v.size(), 10u) << file;
    all.insert(all.end(), v.begin(), v.end());
  }
  ASSERT_GT(all.size(), 3500u);
  std::map<std::string, Tally> by_op;
  int failures = 0;
  for (const Vector& v : all) {
    bool clipped = false;
    const Interval r = apply_interval(v.op, v.a, v.b, v.imm, clipped);
    std::string label(name(v.op));
    if (v.op == Opcode::PowInt) label = "powi";
    Tally& t = by_op[label];
    ++t.vectors;
    if (v.want.empty()) {
      t.exact += r.empty();
      t.not_empty += !r.empty();
      continue;
    }
    const bool sound = !r.empty() && r.lo <= v.want.lo && r.hi >= v.want.hi;
    if (!sound) {
      ++t.unsound;
      if (++failures <= 20) {
        std::string args = show(v.a);
        if (arity(v.op) == 2) args.append(" ").append(show(v.b));
        if (v.op == Opcode::PowInt) args.append(" ").append(std::to_string(v.imm));
        ADD_FAILURE() << "unsound at " << v.where << ": " << name(v.op) << " " << args << " -> " << show(r)
                      << ", expected " << show(v.want);
      }
      continue;
    }
    bool exact = true;
    for (auto [got, want] : {std::pair{r.lo, v.want.lo}, std::pair{r.hi, v.want.hi}}) {
      if (std::isinf(want)) continue;  // then got == want (containment)
      if (std::isinf(got)) {
        ++t.to_infinity;
        exact = false;
        continue;
      }
      const int64_t d = std::llabs(ordinal(got) - ordinal(want));
      if (d > kLoose) {
        ++t.loose;
      } else {
        t.extra.push_back(d);
      }
      exact &= d == 0;
    }
    t.exact += exact;
  }
  std::printf("ITF1788 vectors: op, vectors, unsound, exact (both bounds those of 1788), extra ulps per finite\n"
              "bound (median / max, bounds within 2^20 ulps), bounds further out (loose), bounds lost to\n"
              "infinity, non-empty where IEEE 1788 is empty\n");
  for (auto& [op, t] : by_op) {
    std::sort(t.extra.begin(), t.extra.end());
    const int64_t med = t.extra.empty() ? 0 : t.extra[t.extra.size() / 2];
    const int64_t max = t.extra.empty() ? 0 : t.extra.back();
    std::printf("  %-7s %5d  unsound %3d  exact %5d  extra %4lld / %5lld  loose %3d  to_inf %3d  not_empty %3d\n",
                op.c_str(), t.vectors, t.unsound, t.exact, static_cast<long long>(med),
                static_cast<long long>(max), t.loose, t.to_infinity, t.not_empty);
    EXPECT_EQ(t.unsound, 0) << op;
  }
}

}  // namespace
}  // namespace surf4
