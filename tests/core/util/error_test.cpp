// The error model: every failure surf4 reports is a surf4::Error whose category gives the exit
// status app/main.cpp returns (docs/DESIGN.md §9, §10). Each case makes the real function fail
// the way a user or the machine would, and checks the category main will see.
#include "core/util/error.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <string>

#include "core/expr/compile.h"
#include "core/geom/box.h"
#include "core/io/animation_io.h"
#include "core/io/image_io.h"
#include "core/io/point_io.h"
#include "core/scene/scene.h"
#include "core/os/atomic_file.h"
#include "core/os/process.h"
#include "core/sample/kd_explorer.h"
#include "core/sample/sampler.h"

namespace surf4 {
namespace {

// The category of what `f` throws, which must be a surf4::Error.
ErrorCategory category_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()), "");
    return e.category();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a surf4::Error: " << e.what();
    return ErrorCategory::Internal;
  }
  ADD_FAILURE() << "nothing thrown";
  return ErrorCategory::Internal;
}

const std::string kMissing = "/nonexistent-surf4-folder/file";

TEST(ErrorModel, CategoriesMapToTheDocumentedExitStatuses) {
  EXPECT_EQ(exit_status(ErrorCategory::Usage), 2);
  EXPECT_EQ(exit_status(ErrorCategory::System), 1);
  EXPECT_EQ(exit_status(ErrorCategory::Internal), 1);
  // Usage messages stand alone, as before; the machine's failures say "error: "; a bug says so.
  EXPECT_STREQ(message_prefix(ErrorCategory::Usage), "");
  EXPECT_STREQ(message_prefix(ErrorCategory::System), "error: ");
  EXPECT_NE(std::string(message_prefix(ErrorCategory::Internal)).find("bug"), std::string::npos);
}

TEST(ErrorModel, BadInputIsAUsageError) {
  EXPECT_EQ(category_of([] { compile_map("x +"); }), ErrorCategory::Usage);
  EXPECT_EQ(category_of([] { sample(compile_map("x, y"), Box::cube(3, -2, 2), SampleOptions{}); }), ErrorCategory::Usage);
  EXPECT_EQ(category_of([] { read_points(kMissing + ".ply"); }), ErrorCategory::Usage);
  EXPECT_EQ(category_of([] { read_points("points.xyz"); }), ErrorCategory::Usage);
  EXPECT_EQ(category_of([] { read_scene(kMissing + ".toml"); }), ErrorCategory::Usage);
  EXPECT_EQ(category_of([] { file_format_for("image.bmpx"); }), ErrorCategory::Usage);
  EXPECT_EQ(category_of([] { animation_target("movie.webm"); }), ErrorCategory::Usage);
  EXPECT_EQ(category_of([] { throw UsageError("--frames: needs at least 1 frame"); }), ErrorCategory::Usage);
}

TEST(ErrorModel, TheMachineFailingIsASystemError) {
  // A folder that does not exist: the output cannot be made, whatever its name says.
  EXPECT_EQ(category_of([] { AtomicFile f(kMissing + ".png"); }), ErrorCategory::System);
  EXPECT_EQ(category_of([] { spawn_process({kMissing}, "nothing"); }), ErrorCategory::System);
}

TEST(ErrorModel, AnEscapedLeafBudgetIsABug) {
  // sample() answers it with a SampleError; one that got through would be surf4's bug.
  EXPECT_EQ(category_of([] { throw LeafBudgetExceeded(10, 3); }), ErrorCategory::Internal);
}

TEST(ErrorModel, ExprErrorKeepsItsPlaceAndFullMessage) {
  try {
    compile_map("x + * y");
    FAIL() << "accepted";
  } catch (const Error& e) {
    const auto* expr = dynamic_cast<const ExprError*>(&e);
    ASSERT_NE(expr, nullptr);
    EXPECT_EQ(expr->expression(), "x + * y");
    EXPECT_GE(expr->column(), 0);
    EXPECT_NE(std::string(e.what()).find("x + * y"), std::string::npos);  // the caret display
  }
}

}  // namespace
}  // namespace surf4
