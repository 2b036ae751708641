#include "services/common/call_gate.h"

#include <algorithm>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_replace.h"
#include "absl/strings/strip.h"

namespace radish {
namespace {

// What a stream's ticket releases: its slot, its share and its client's count.
struct StreamHold {
  CallGate* gate;
  std::string client;
};

}  // namespace

CallGate::CallGate(BearerTokenChecker tokens, int max_concurrent_calls)
    : CallGate(std::move(tokens),
               CallGateOptions{.max_concurrent_calls = max_concurrent_calls}) {}

CallGate::CallGate(BearerTokenChecker tokens, CallGateOptions options)
    : tokens_(std::move(tokens)),
      options_(options),
      max_calls_(options.max_concurrent_calls),
      max_streams_(max_calls_ > 0
                       ? max_calls_ - std::clamp(options.reserved_unary_calls,
                                                 0, max_calls_ - 1)
                       : 0) {}

absl::StatusOr<CallGate::Ticket> CallGate::Admit(
    const grpc::ServerContextBase& context, CallKind kind) {
  // peer() asks gRPC for a string; only streams need it.
  return Admit(context.client_metadata(),
               kind == CallKind::kStream ? context.peer() : std::string(),
               kind);
}

absl::Status CallGate::TakeSlot() {
  const int now = in_flight_.fetch_add(1) + 1;
  if (max_calls_ > 0 && now > max_calls_) {
    Release();
    return absl::ResourceExhaustedError(
        absl::StrCat("the server already has ", max_calls_,
                     " calls in flight (--max_concurrent_calls ", max_calls_,
                     "); retry later"));
  }
  return absl::OkStatus();
}

absl::StatusOr<CallGate::Ticket> CallGate::Admit(
    const std::multimap<grpc::string_ref, grpc::string_ref>& metadata,
    absl::string_view peer, CallKind kind) {
  if (absl::Status s = tokens_.Check(metadata); !s.ok()) return s;
  if (kind == CallKind::kUnary) {
    if (absl::Status s = TakeSlot(); !s.ok()) return s;
    // Any non-null pointer will do; only the deleter matters.
    return Ticket(static_cast<void*>(this),
                  [](void* gate) { static_cast<CallGate*>(gate)->Release(); });
  }

  std::string client = ClientAddress(peer);
  {
    absl::MutexLock lock(&mu_);
    const int per_client = options_.max_streams_per_client;
    int& count = streams_by_client_[client];
    absl::Status refused;
    if (per_client > 0 && count >= per_client) {
      refused = absl::ResourceExhaustedError(absl::StrCat(
          "this client (", client.empty() ? "unknown address" : client,
          ") already has ", count,
          " streams open, the most one client may have "
          "(--max_streams_per_client ",
          per_client, "); finish one first"));
    } else if (max_streams_ > 0 && streams_.load() >= max_streams_) {
      refused = absl::ResourceExhaustedError(absl::StrCat(
          "the server already has ", max_streams_,
          " streams in flight, the most it takes (--max_concurrent_calls ",
          max_calls_, " less --unary_reserved_calls ",
          max_calls_ - max_streams_, " kept for other calls); retry later"));
    } else {
      refused = TakeSlot();
    }
    if (!refused.ok()) {
      if (count == 0) streams_by_client_.erase(client);
      return refused;
    }
    ++count;
    streams_.fetch_add(1);
  }
  auto* hold = new StreamHold{this, std::move(client)};
  return Ticket(static_cast<void*>(hold), [](void* p) {
    std::unique_ptr<StreamHold> h(static_cast<StreamHold*>(p));
    h->gate->ReleaseStream(h->client);
  });
}

void CallGate::Release() { in_flight_.fetch_sub(1); }

void CallGate::ReleaseStream(const std::string& client) {
  {
    absl::MutexLock lock(&mu_);
    auto it = streams_by_client_.find(client);
    if (it != streams_by_client_.end() && --it->second <= 0) {
      streams_by_client_.erase(it);
    }
    streams_.fetch_sub(1);
  }
  Release();
}

absl::StatusOr<CallGate::Ticket> AdmitCall(
    CallGate* gate, const grpc::ServerContextBase& context, CallKind kind) {
  if (gate == nullptr) return CallGate::Ticket();
  return gate->Admit(context, kind);
}

std::string ClientAddress(absl::string_view peer) {
  std::string p = absl::StrReplaceAll(peer, {{"%5B", "["}, {"%5D", "]"}});
  absl::string_view rest = p;
  std::string host;
  if (absl::ConsumePrefix(&rest, "ipv4:")) {
    host = std::string(rest.substr(0, rest.rfind(':')));
  } else if (absl::ConsumePrefix(&rest, "ipv6:")) {
    if (absl::ConsumePrefix(&rest, "[")) {
      host = std::string(rest.substr(0, rest.find(']')));
    } else {
      host = std::string(rest.substr(0, rest.rfind(':')));
    }
    // A dual-stack socket sees IPv4 clients as ::ffff:a.b.c.d.
    absl::string_view h = host;
    if (absl::ConsumePrefix(&h, "::ffff:") && absl::StrContains(h, '.')) {
      host = std::string(h);
    }
  } else {
    return std::string(peer);
  }
  return host;
}

}  // namespace radish
