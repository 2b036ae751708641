// DescriptorParams: sizes, validation, identity keys and their parser.
#include "services/extractor/descriptor/record/descriptor.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;

DescriptorParams TwoFrames() {
  DescriptorParams p;
  p.align = Alignment::kNone;
  p.frames = {Alignment::kNone, Alignment::kCpca};
  return p;
}

TEST(DescriptorParams, SizesScaleWithTheFrames) {
  DescriptorParams p;
  EXPECT_EQ(p.frame_count(), 1);
  EXPECT_EQ(p.global_size(), 72);
  EXPECT_EQ(p.local_size(), 468);
  p = TwoFrames();
  EXPECT_EQ(p.frame_count(), 2);
  EXPECT_EQ(p.frame_global_size(), 72);
  EXPECT_EQ(p.global_size(), 144);
  EXPECT_EQ(p.local_size(), 936);
  p.frames.push_back(Alignment::kPca);
  p.bin_degrees = 15;
  EXPECT_EQ(p.global_size(), 3 * 12 * 24);
  EXPECT_EQ(p.local_size(), 3 * 468);
}

TEST(DescriptorParams, OneFrameEqualToAlignIsTheDefault) {
  DescriptorParams explicit_frame;
  explicit_frame.frames = {Alignment::kNone};
  EXPECT_TRUE(explicit_frame == DescriptorParams{});
  EXPECT_TRUE(ValidateParams(explicit_frame).ok());
  EXPECT_FALSE(TwoFrames() == DescriptorParams{});
  DescriptorParams sqrt_values;
  sqrt_values.sqrt_values = true;
  EXPECT_FALSE(sqrt_values == DescriptorParams{});
}

TEST(ParamsKey, DefaultAndSingleFrameKeysAreUnchanged) {
  const std::string spec_key =
      "bin=30,grid=3,offset=0,width=256,align=none,views=13";
  EXPECT_EQ(ParamsKey(DescriptorParams{}), spec_key);
  DescriptorParams p;
  p.frames = {Alignment::kNone};
  EXPECT_EQ(ParamsKey(p), spec_key);
  p.align = Alignment::kCpca;
  p.frames = {};
  EXPECT_EQ(ParamsKey(p),
            "bin=30,grid=3,offset=0,width=256,align=cpca,views=13");
}

TEST(ParamsKey, FramesAndSqrtValuesHaveTheirOwnKeys) {
  DescriptorParams p = TwoFrames();
  p.grid = 2;
  p.gray_offset = 0.25;
  p.sqrt_values = true;
  EXPECT_EQ(ParamsKey(p),
            "bin=30,grid=2,offset=0.25,width=256,align=none+cpca,values=sqrt,"
            "views=13");
  p.sqrt_values = false;
  EXPECT_EQ(ParamsKey(p),
            "bin=30,grid=2,offset=0.25,width=256,align=none+cpca,views=13");
  DescriptorParams one;
  one.sqrt_values = true;
  EXPECT_EQ(ParamsKey(one),
            "bin=30,grid=3,offset=0,width=256,align=none,values=sqrt,views=13");
  // Frame order is part of the identity: [G_cpca | G_none] is another vector.
  DescriptorParams swapped;
  swapped.align = Alignment::kCpca;
  swapped.frames = {Alignment::kCpca, Alignment::kNone};
  EXPECT_NE(ParamsKey(swapped), ParamsKey(TwoFrames()));
}

TEST(ValidateParams, AcceptsTwoAndThreeDistinctFrames) {
  EXPECT_TRUE(ValidateParams(TwoFrames()).ok());
  DescriptorParams p;
  p.align = Alignment::kPca;
  p.frames = {Alignment::kPca, Alignment::kCpca, Alignment::kNone};
  EXPECT_TRUE(ValidateParams(p).ok()) << ValidateParams(p);
}

TEST(ValidateParams, NamesBadFrames) {
  DescriptorParams p = TwoFrames();
  p.frames = {Alignment::kNone, Alignment::kNone};
  absl::Status s = ValidateParams(p);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), AllOf(HasSubstr("frames"), HasSubstr("none+none"),
                                 HasSubstr("twice")));

  p.frames = {Alignment::kNone, Alignment::kPca, Alignment::kCpca,
              Alignment::kPca};
  s = ValidateParams(p);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(), AllOf(HasSubstr("frames"), HasSubstr("at most 3")));

  p.frames = {Alignment::kNone, static_cast<Alignment>(7)};
  s = ValidateParams(p);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(),
              AllOf(HasSubstr("frames is none+7"), HasSubstr("frame 2")));

  p.frames = {Alignment::kCpca, Alignment::kNone};  // align is none
  s = ValidateParams(p);
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(s.message(),
              AllOf(HasSubstr("first frame"), HasSubstr("align is none")));

  p = {};
  p.align = static_cast<Alignment>(9);
  EXPECT_THAT(ValidateParams(p).message(), HasSubstr("align is 9"));
}

TEST(ParseParamsKey, InvertsParamsKey) {
  DescriptorParams p;
  p.bin_degrees = 15;
  p.grid = 4;
  p.gray_offset = 0.25;
  p.image_size = 128;
  p.align = Alignment::kCpca;
  for (int variant = 0; variant < 4; ++variant) {
    DescriptorParams q = p;
    if (variant & 1) q.frames = {Alignment::kCpca, Alignment::kNone};
    if (variant & 2) q.sqrt_values = true;
    absl::StatusOr<DescriptorParams> back = ParseParamsKey(ParamsKey(q));
    ASSERT_TRUE(back.ok()) << back.status();
    EXPECT_TRUE(*back == q) << ParamsKey(q);
    EXPECT_EQ(back->frames, q.frames) << ParamsKey(q);
    EXPECT_EQ(ParamsKey(*back), ParamsKey(q));
  }
  DescriptorParams three = TwoFrames();
  three.frames.push_back(Alignment::kPca);
  absl::StatusOr<DescriptorParams> back = ParseParamsKey(ParamsKey(three));
  ASSERT_TRUE(back.ok()) << back.status();
  EXPECT_EQ(back->frames, three.frames);
  EXPECT_EQ(back->align, Alignment::kNone);
  // A single frame stays implicit, so the default parses to the default.
  back = ParseParamsKey(ParamsKey(DescriptorParams{}));
  ASSERT_TRUE(back.ok());
  EXPECT_TRUE(back->frames.empty());
  EXPECT_FALSE(back->sqrt_values);
}

TEST(ParseParamsKey, RejectsMalformedKeys) {
  for (const char* key :
       {"", "bin=30", "bin=30,grid=3,offset=0,width=256,align=none+,views=13",
        "bin=x,grid=3,offset=0,width=256,align=none,views=13",
        "bin=30,grid=3,offset=0,width=256,align=sideways,views=13",
        "bin=30,grid=3,offset=0,width=256,align=none+sideways,views=13",
        "bin=30,grid=3,offset=0,width=256,align=none,values=cube,views=13",
        "bin=30,grid=3,offset=0,width=256,align=none,values=sqrt,"
        "values=sqrt,views=13",
        "bin=30,grid=3,offset=0,width=256,values=sqrt,views=13",
        "bin=30,grid=3,offset=0,width=256,align=none,views=13,colour=red"}) {
    EXPECT_EQ(ParseParamsKey(key).status().code(),
              absl::StatusCode::kInvalidArgument)
        << key;
  }
}

}  // namespace
}  // namespace radish
