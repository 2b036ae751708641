// services/common/status_to_grpc.h: code, message and error reason survive
// absl::Status -> grpc::Status -> absl::Status and absl::Status -> ItemError
// -> absl::Status; a status without a reason sends no details, and details
// that are garbage, of another kind or of an unknown reason read as none.
#include "services/common/status_to_grpc.h"

#include "gtest/gtest.h"
#include "index/error_reason.h"
#include "radish/v1/error_reason.pb.h"

namespace radish {
namespace {

using index::ErrorReason;
using index::WithErrorReason;

absl::Status Refused(ErrorReason reason) {
  return WithErrorReason(reason,
                         absl::FailedPreconditionError("descriptor refused"));
}

TEST(StatusToGrpcTest, EveryReasonRoundTripsThroughGrpcStatus) {
  for (ErrorReason r : index::kErrorReasons) {
    const grpc::Status wire = ToGrpcStatus(Refused(r));
    EXPECT_EQ(wire.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_EQ(wire.error_message(), "descriptor refused");
    const absl::Status back = FromGrpcStatus(wire);
    EXPECT_EQ(back.code(), absl::StatusCode::kFailedPrecondition);
    EXPECT_EQ(back.message(), "descriptor refused");
    EXPECT_EQ(ErrorReasonOf(back), r) << index::ErrorReasonName(r);
  }
}

TEST(StatusToGrpcTest, DetailsAreAnRpcStatusHoldingAnErrorDetail) {
  const grpc::Status wire = ToGrpcStatus(Refused(ErrorReason::kInvalidId));
  v1::RpcStatus details;
  ASSERT_TRUE(details.ParseFromString(wire.error_details()));
  EXPECT_EQ(details.code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_EQ(details.message(), "");  // the status carries it once
  ASSERT_EQ(details.details_size(), 1);
  EXPECT_EQ(details.details(0).type_url(),
            "type.googleapis.com/radish.v1.ErrorDetail");
  v1::ErrorDetail detail;
  ASSERT_TRUE(details.details(0).UnpackTo(&detail));
  EXPECT_EQ(detail.reason(), v1::INVALID_ID);
}

TEST(StatusToGrpcTest, NoReasonNoDetails) {
  const grpc::Status wire = ToGrpcStatus(absl::NotFoundError("no item"));
  EXPECT_EQ(wire.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(wire.error_message(), "no item");
  EXPECT_TRUE(wire.error_details().empty());
  const absl::Status back = FromGrpcStatus(wire);
  EXPECT_EQ(back, absl::NotFoundError("no item"));  // payloads compare too
  EXPECT_EQ(ErrorReasonOf(back), ErrorReason::kUnspecified);
  EXPECT_TRUE(ToGrpcStatus(absl::OkStatus()).ok());
  EXPECT_TRUE(FromGrpcStatus(grpc::Status::OK).ok());
}

TEST(StatusToGrpcTest, DetailsThatAreNoReasonReadAsNone) {
  v1::RpcStatus unknown;
  v1::ErrorDetail later;
  later.set_reason(static_cast<v1::ErrorReason>(99));  // a newer server's
  unknown.add_details()->PackFrom(later);
  v1::RpcStatus other;
  other.add_details()->PackFrom(v1::ItemError());  // another kind of detail
  for (const std::string& details :
       {std::string("\xff\xff not a message"), unknown.SerializeAsString(),
        other.SerializeAsString()}) {
    const absl::Status back = FromGrpcStatus(
        grpc::Status(grpc::StatusCode::INVALID_ARGUMENT, "bad", details));
    EXPECT_EQ(back.code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(back.message(), "bad");
    EXPECT_EQ(ErrorReasonOf(back), ErrorReason::kUnspecified);
  }
  // The first ErrorDetail is the one read.
  v1::RpcStatus mixed = other;
  v1::ErrorDetail mismatch;
  mismatch.set_reason(v1::IDENTITY_MISMATCH);
  mixed.add_details()->PackFrom(mismatch);
  EXPECT_EQ(ErrorReasonOf(FromGrpcStatus(
                grpc::Status(grpc::StatusCode::FAILED_PRECONDITION, "x",
                             mixed.SerializeAsString()))),
            ErrorReason::kIdentityMismatch);
}

TEST(StatusToGrpcTest, ItemErrorsCarryTheReason) {
  for (ErrorReason r : index::kErrorReasons) {
    v1::ItemError e;
    ToItemError(Refused(r), &e);
    EXPECT_EQ(e.code(), grpc::StatusCode::FAILED_PRECONDITION);
    EXPECT_EQ(e.message(), "descriptor refused");
    EXPECT_EQ(static_cast<int>(e.reason()), static_cast<int>(r));
    EXPECT_EQ(ErrorReasonOf(e), r);
    const absl::Status back = FromItemError(e);
    EXPECT_EQ(back, Refused(r));
    EXPECT_EQ(ErrorReasonOf(back), r);
  }
  v1::ItemError plain;
  ToItemError(absl::AlreadyExistsError("stored"), &plain);
  EXPECT_EQ(plain.reason(), v1::REASON_UNSPECIFIED);
  EXPECT_EQ(ErrorReasonOf(plain), ErrorReason::kUnspecified);
  EXPECT_EQ(FromItemError(plain), absl::AlreadyExistsError("stored"));
  v1::ItemError later = plain;
  later.set_reason(static_cast<v1::ErrorReason>(99));
  EXPECT_EQ(ErrorReasonOf(later), ErrorReason::kUnspecified);
  EXPECT_TRUE(FromItemError(v1::ItemError()).ok());
}

}  // namespace
}  // namespace radish
