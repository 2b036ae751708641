// Admission of a radish call, checked first thing in every service method:
// the bearer token (when tokens are configured), then a slot under
// --max_concurrent_calls. The health and reflection services never ask, so
// they stay open.
//
// Streams the client keeps open for as long as it likes (Insert,
// DescribeStream) are held to less: at most max_streams_per_client from one
// client address, and never the last reserved_unary_calls slots, so one
// client's streams cannot shut everyone else out.
//
// Not an AuthMetadataProcessor: gRPC asserts when one is set on insecure
// credentials, and tokens must work without TLS too. Not a server
// interceptor: an interceptor cannot end a callback call with a status of
// its choosing before the method runs.
#ifndef RADISH_SERVICES_COMMON_CALL_GATE_H_
#define RADISH_SERVICES_COMMON_CALL_GATE_H_

#include <grpcpp/server_context.h>

#include <atomic>
#include <map>
#include <memory>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/synchronization/mutex.h"
#include "services/common/bearer_tokens.h"

namespace radish {

// What a call holds while it runs. kStream: a call the client decides the
// length of (Insert, DescribeStream); kUnary: the rest, searches included
// (the server decides when they end).
enum class CallKind { kUnary, kStream };

struct CallGateOptions {
  // <= 0: no limit (and nothing reserved).
  int max_concurrent_calls = 0;
  // Slots streams may not take; clamped below max_concurrent_calls.
  int reserved_unary_calls = 0;
  // Streams one client address may have open; <= 0: no limit.
  int max_streams_per_client = 0;
};

class CallGate {
 public:
  // `max_concurrent_calls` <= 0: no limit. Tokens empty: no authentication.
  // Nothing reserved, no per-client limit.
  CallGate(BearerTokenChecker tokens, int max_concurrent_calls);
  CallGate(BearerTokenChecker tokens, CallGateOptions options);

  // Holds one slot; released when the last copy goes. Keep it until the call
  // has finished.
  using Ticket = std::shared_ptr<void>;

  // A ticket, or UnauthenticatedError (token missing or wrong), or
  // ResourceExhaustedError naming the limit reached (--max_concurrent_calls,
  // --unary_reserved_calls or --max_streams_per_client).
  absl::StatusOr<Ticket> Admit(const grpc::ServerContextBase& context,
                               CallKind kind = CallKind::kUnary);
  // The same for a call with this metadata from `peer` (as
  // ServerContext::peer() writes it).
  absl::StatusOr<Ticket> Admit(
      const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
      absl::string_view peer, CallKind kind) ABSL_LOCKS_EXCLUDED(mu_);

  int in_flight() const { return in_flight_.load(); }
  int streams() const { return streams_.load(); }
  bool requires_token() const { return tokens_.enabled(); }
  // True while every slot is taken: no call at all would be admitted.
  bool saturated() const {
    return max_calls_ > 0 && in_flight_.load() >= max_calls_;
  }
  const CallGateOptions& options() const { return options_; }

 private:
  void Release();
  void ReleaseStream(const std::string& client) ABSL_LOCKS_EXCLUDED(mu_);
  absl::Status TakeSlot();  // in_flight_ under max_calls_

  const BearerTokenChecker tokens_;
  const CallGateOptions options_;
  const int max_calls_;
  const int max_streams_;  // max_calls_ less the reserve; <= 0: no limit
  std::atomic<int> in_flight_{0};
  std::atomic<int> streams_{0};
  absl::Mutex mu_;
  absl::flat_hash_map<std::string, int> streams_by_client_ ABSL_GUARDED_BY(mu_);
};

// Admits through `gate`, or OK with an empty ticket when `gate` is null (an
// open service, as in-process tests build them).
absl::StatusOr<CallGate::Ticket> AdmitCall(
    CallGate* gate, const grpc::ServerContextBase& context,
    CallKind kind = CallKind::kUnary);

// The client's address in a gRPC peer string, without the port:
// "ipv4:10.0.0.7:40112" -> "10.0.0.7", "ipv6:[::1]:40112" -> "::1" (an
// IPv4-mapped "::ffff:10.0.0.7" -> "10.0.0.7"); anything else (unix:...)
// whole.
std::string ClientAddress(absl::string_view peer);

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_CALL_GATE_H_
