// Animation outputs by name (core/io/animation_io.h): GIF, MP4 or an image sequence.
#include <gtest/gtest.h>

#include "core/io/animation_io.h"
#include "core/io/image_io.h"

namespace {

TEST(AnimationTarget, NamesPickTheFormat) {
  EXPECT_EQ(surf4::animation_target("x/a.GIF").kind, surf4::AnimationKind::Gif);
  EXPECT_EQ(surf4::animation_target("a.mp4").kind, surf4::AnimationKind::Mp4);
  const surf4::AnimationTarget s = surf4::animation_target("f/frame_%04d.exr");
  EXPECT_EQ(s.kind, surf4::AnimationKind::Sequence);
  EXPECT_EQ(s.format, surf4::Image::Format::RGBAF32);
  EXPECT_EQ(surf4::sequence_frame_path("f/frame_%04d.png", 12), "f/frame_0012.png");
  EXPECT_EQ(surf4::sequence_frame_path("100%%_%d.png", 3), "100%_3.png");
  EXPECT_THROW(surf4::animation_target("a.webm"), surf4::AnimationFileError);
  EXPECT_THROW(surf4::animation_target("a_%s.png"), surf4::AnimationFileError);
  EXPECT_THROW(surf4::animation_target("a_%04d.gif"), surf4::AnimationFileError);
}

}  // namespace
