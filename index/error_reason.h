// Why the index refused something, in a form a client acts on: the reason,
// never the message (which is for people and may be reworded). It rides on
// the absl::Status as a payload; services/common/status_to_grpc.h carries it
// over the wire as radish.v1.ErrorReason (error_reason.proto), in an
// ItemError's `reason` or in a call status's error details.
//
// Header-only (absl alone), so the services and the CLI read reasons without
// linking the index library.
#ifndef RADISH_INDEX_ERROR_REASON_H_
#define RADISH_INDEX_ERROR_REASON_H_

#include "absl/status/status.h"
#include "absl/strings/cord.h"
#include "absl/strings/string_view.h"

namespace radish::index {

// The numbers are radish.v1.ErrorReason's (status_to_grpc checks it).
enum class ErrorReason : int {
  // No reason a client acts on: go by the code.
  kUnspecified = 0,
  // The descriptor's version, parameters or metric are not the index's
  // (descriptors of different identities are never compared): the index was
  // filled with other descriptor parameters.
  kIdentityMismatch = 1,
  // A descriptor value outside the range its record kind holds
  // (IndexOptions::value_bounds).
  kValueOutOfRange = 2,
  // An id that is empty or longer than kMaxIdBytes.
  kInvalidId = 3,
  // An id sent twice on one Insert stream, or twice in one batch (a
  // Delete's ids).
  kDuplicateId = 4,
  // A bulk load (Index::StartBulkLoad) is running: searches and other writes
  // wait until it commits (Unavailable).
  kBulkLoadInProgress = 5,
};

// Every reason but kUnspecified, for tables and tests.
inline constexpr ErrorReason kErrorReasons[] = {
    ErrorReason::kIdentityMismatch, ErrorReason::kValueOutOfRange,
    ErrorReason::kInvalidId, ErrorReason::kDuplicateId,
    ErrorReason::kBulkLoadInProgress};

// The payload's type URL; its value is the reason's name.
inline constexpr absl::string_view kErrorReasonTypeUrl =
    "type.radish.dev/radish.v1.ErrorReason";

// The proto's name of `reason`: "IDENTITY_MISMATCH", "REASON_UNSPECIFIED".
constexpr absl::string_view ErrorReasonName(ErrorReason reason) {
  switch (reason) {
    case ErrorReason::kUnspecified:
      break;
    case ErrorReason::kIdentityMismatch:
      return "IDENTITY_MISMATCH";
    case ErrorReason::kValueOutOfRange:
      return "VALUE_OUT_OF_RANGE";
    case ErrorReason::kInvalidId:
      return "INVALID_ID";
    case ErrorReason::kDuplicateId:
      return "DUPLICATE_ID";
    case ErrorReason::kBulkLoadInProgress:
      return "BULK_LOAD_IN_PROGRESS";
  }
  return "REASON_UNSPECIFIED";
}

// `status` with `reason` attached in place of any reason it had; an OK
// status stays OK (it carries no payloads), kUnspecified removes the reason.
// The reason comes first so that it reads first where the error is made:
//   return WithErrorReason(ErrorReason::kInvalidId,
//                          absl::InvalidArgumentError(...));
inline absl::Status WithErrorReason(ErrorReason reason, absl::Status status) {
  if (reason == ErrorReason::kUnspecified) {
    status.ErasePayload(kErrorReasonTypeUrl);
  } else {
    status.SetPayload(kErrorReasonTypeUrl, absl::Cord(ErrorReasonName(reason)));
  }
  return status;
}

// The reason attached to `status`: kUnspecified when it has none (OK
// included) or one this build does not know.
inline ErrorReason ErrorReasonOf(const absl::Status& status) {
  const auto payload = status.GetPayload(kErrorReasonTypeUrl);
  if (!payload.has_value()) return ErrorReason::kUnspecified;
  for (ErrorReason r : kErrorReasons) {
    if (*payload == ErrorReasonName(r)) return r;
  }
  return ErrorReason::kUnspecified;
}

}  // namespace radish::index

#endif  // RADISH_INDEX_ERROR_REASON_H_
