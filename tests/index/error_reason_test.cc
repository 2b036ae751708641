// index/error_reason.h: the reason rides on the status as a payload, and the
// library attaches it where it refuses an identity, a value out of range, an
// invalid id or a repeated one; every other error has none.
#include "index/error_reason.h"

#include <cmath>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "index/descriptor_record.h"
#include "index/index.h"
#include "index/storage/memory_store.h"
#include "tests/index/test_descriptors.h"

namespace radish::index {
namespace {

TEST(ErrorReasonTest, AttachesReadsAndReplaces) {
  for (ErrorReason r : kErrorReasons) {
    const absl::Status s =
        WithErrorReason(r, absl::InvalidArgumentError("refused"));
    EXPECT_EQ(ErrorReasonOf(s), r) << ErrorReasonName(r);
    EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(s.message(), "refused");
  }
  absl::Status s = WithErrorReason(ErrorReason::kInvalidId,
                                   absl::InvalidArgumentError("refused"));
  s = WithErrorReason(ErrorReason::kDuplicateId, s);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kDuplicateId);
  s = WithErrorReason(ErrorReason::kUnspecified, s);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kUnspecified);
  EXPECT_FALSE(s.GetPayload(kErrorReasonTypeUrl).has_value());
}

TEST(ErrorReasonTest, NoneUnknownAndOkAreUnspecified) {
  EXPECT_EQ(ErrorReasonOf(absl::InvalidArgumentError("x")),
            ErrorReason::kUnspecified);
  absl::Status future = absl::InvalidArgumentError("x");
  future.SetPayload(kErrorReasonTypeUrl, absl::Cord("A_LATER_REASON"));
  EXPECT_EQ(ErrorReasonOf(future), ErrorReason::kUnspecified);
  const absl::Status ok =
      WithErrorReason(ErrorReason::kInvalidId, absl::OkStatus());
  EXPECT_TRUE(ok.ok());
  EXPECT_EQ(ErrorReasonOf(ok), ErrorReason::kUnspecified);
}

TEST(ErrorReasonTest, NamesAreTheProtosAndDistinct) {
  EXPECT_EQ(ErrorReasonName(ErrorReason::kUnspecified), "REASON_UNSPECIFIED");
  EXPECT_EQ(ErrorReasonName(ErrorReason::kIdentityMismatch),
            "IDENTITY_MISMATCH");
  EXPECT_EQ(ErrorReasonName(ErrorReason::kValueOutOfRange),
            "VALUE_OUT_OF_RANGE");
  EXPECT_EQ(ErrorReasonName(ErrorReason::kInvalidId), "INVALID_ID");
  EXPECT_EQ(ErrorReasonName(ErrorReason::kDuplicateId), "DUPLICATE_ID");
}

Descriptor Valid() { return testing::DescriptorGenerator(1).Next(); }

TEST(ErrorReasonTest, IdChecks) {
  EXPECT_EQ(ErrorReasonOf(ValidateId("", "the id")), ErrorReason::kInvalidId);
  EXPECT_EQ(ErrorReasonOf(ValidateId(std::string(kMaxIdBytes + 1, 'x'), "id")),
            ErrorReason::kInvalidId);
  EXPECT_TRUE(ValidateId(std::string(kMaxIdBytes, 'x'), "id").ok());
  const std::vector<DescriptorRecord> batch = {{"a", Valid(), ""},
                                               {"a", Valid(), ""}};
  EXPECT_EQ(ErrorReasonOf(ValidateBatch(batch, nullptr)),
            ErrorReason::kDuplicateId);
}

TEST(ErrorReasonTest, IdentityChecks) {
  const Descriptor d = Valid();
  const DescriptorIdentity locked = d.identity();
  Descriptor other_params = d;
  other_params.params = "bin=30,grid=4,offset=0,width=256,align=none,views=13";
  absl::Status s = CheckIdentity(locked, other_params, "item 'x'");
  EXPECT_EQ(s.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kIdentityMismatch);
  Descriptor other_version = d;
  other_version.version = "radish-rd/2";
  EXPECT_EQ(ErrorReasonOf(CheckIdentity(locked, other_version, "x")),
            ErrorReason::kIdentityMismatch);
  Descriptor other_metric = d;
  other_metric.metric = DistanceMetric::kL2;
  EXPECT_EQ(ErrorReasonOf(CheckIdentity(locked, other_metric, "x")),
            ErrorReason::kIdentityMismatch);
  // Same identity, wrong sizes: a malformed descriptor, not another kind.
  Descriptor short_l = d;
  short_l.l.pop_back();
  s = CheckIdentity(locked, short_l, "x");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kUnspecified);
  Descriptor nan = d;
  nan.g[0] = std::nanf("");
  s = ValidateDescriptor(nan, "x");
  EXPECT_EQ(s.code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(ErrorReasonOf(s), ErrorReason::kUnspecified);
}

TEST(ErrorReasonTest, ValueBounds) {
  Descriptor d = Valid();
  ValueBounds bounds;
  bounds.upper.assign(d.g.size() + d.l.size(), 1.0f);
  EXPECT_TRUE(CheckValueBounds(d, bounds, "x").ok());
  d.l[3] = 1.5f;
  EXPECT_EQ(ErrorReasonOf(CheckValueBounds(d, bounds, "x")),
            ErrorReason::kValueOutOfRange);
}

// The reasons come out of the Index unchanged.
TEST(ErrorReasonTest, ThroughTheIndex) {
  IndexOptions o;
  o.backend.background_rebuild = false;
  o.value_bounds = [](const DescriptorIdentity&) -> std::optional<ValueBounds> {
    ValueBounds b;
    b.upper.assign(testing::kG + testing::kL, 1.0f);
    return b;
  };
  auto created = Index::Create(NewMemoryStore(), o);
  ASSERT_TRUE(created.ok()) << created.status();
  std::unique_ptr<Index> index = *std::move(created);
  testing::DescriptorGenerator gen(2);
  ASSERT_TRUE(index->Upsert(gen.Records(0, 5)).ok());

  Descriptor other = gen.Next();
  other.params = "bin=30,grid=4,offset=0,width=256,align=none,views=13";
  EXPECT_EQ(ErrorReasonOf(index->Upsert({{"other", other, ""}})),
            ErrorReason::kIdentityMismatch);
  EXPECT_EQ(ErrorReasonOf(index->Search(other, {}).status()),
            ErrorReason::kIdentityMismatch);
  EXPECT_EQ(ErrorReasonOf(
                index->Search(std::vector<Descriptor>{gen.Next(), other}, {})
                    .status()),
            ErrorReason::kIdentityMismatch);
  Descriptor high = gen.Next();
  high.g[0] = 2.0f;
  EXPECT_EQ(ErrorReasonOf(index->Search(high, {}).status()),
            ErrorReason::kValueOutOfRange);
  EXPECT_EQ(ErrorReasonOf(index->Get("").status()), ErrorReason::kInvalidId);
  EXPECT_EQ(
      ErrorReasonOf(
          index->SearchById(std::string(kMaxIdBytes + 1, 'x'), {}).status()),
      ErrorReason::kInvalidId);
  EXPECT_EQ(ErrorReasonOf(index->Delete({""})), ErrorReason::kInvalidId);
  EXPECT_EQ(ErrorReasonOf(index->Delete({testing::IdOf(1), testing::IdOf(1)})),
            ErrorReason::kDuplicateId);
  // Errors clients have no reason to tell apart carry none.
  const absl::Status missing = index->Get("missing").status();
  EXPECT_EQ(missing.code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(ErrorReasonOf(missing), ErrorReason::kUnspecified);
  EXPECT_EQ(ErrorReasonOf(index->Delete({"missing"})),
            ErrorReason::kUnspecified);
}

}  // namespace
}  // namespace radish::index
