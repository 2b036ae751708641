// A blocking client of radish-index for the CLI: one channel, a deadline on
// every call, errors that name the address and what to start (spec §2, §3).
//
// Unary calls and Search block until done. Insert is a bidirectional stream:
// OpenInsert() returns an InsertStream whose Write() may be called from one
// thread while Read() is called from another (gRPC's synchronous streams allow
// one writer and one reader at a time). Not otherwise thread-safe.
#ifndef RADISH_CLIENTS_RADISH_INDEX_CLIENT_H_
#define RADISH_CLIENTS_RADISH_INDEX_CLIENT_H_

#include <chrono>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "clients/radish/rpc_channel.h"
#include "radish/v1/index.grpc.pb.h"

namespace radish::cli {

class IndexClient {
 public:
  IndexClient(std::string address, std::chrono::milliseconds deadline,
              const ChannelSecurity& security = {});

  const std::string& address() const { return address_; }

  absl::StatusOr<v1::StatsResponse> Stats();
  // One page of the scroll (ListRequest): items after `after`.
  absl::StatusOr<v1::ListResponse> List(const std::string& after,
                                        uint32_t limit, bool with_descriptors);
  // NotFoundError for an unknown id.
  absl::StatusOr<v1::GetResponse> Get(const std::string& id);
  // All or nothing (index.proto): the number deleted, or the server's error.
  absl::StatusOr<uint64_t> Delete(const std::vector<std::string>& ids);
  // Calls `on_result` for each result as it arrives, in rank order; returns
  // the stream's final status.
  // `on_ranking`, when set, is called once with how the index ranks
  // (SearchResponse.ranking), before the first result.
  absl::Status Search(
      const v1::SearchRequest& request,
      const std::function<void(const v1::SearchResult&)>& on_result,
      const std::function<void(const v1::Ranking&)>& on_ranking = nullptr);

  // One Insert stream with its own deadline (ClientStream): one
  // acknowledgement per request, in request order.
  using InsertStream = ClientStream<v1::InsertRequest, v1::InsertResponse>;
  std::unique_ptr<InsertStream> OpenInsert(std::chrono::milliseconds deadline);
  // Many queries in one call (SearchStream), answered in request order.
  using SearchStream =
      ClientStream<v1::SearchStreamRequest, v1::SearchStreamResponse>;
  std::unique_ptr<SearchStream> OpenSearchStream(
      std::chrono::milliseconds deadline);

  // A gRPC status as an absl::Status; UNAVAILABLE becomes "cannot reach
  // radish-index at ADDR ...; start it with `radish-index --listen ADDR` or
  // pass --index HOST:PORT".
  absl::Status Explain(const grpc::Status& status) const;

 private:
  void SetDeadline(grpc::ClientContext* ctx) const;

  std::string address_;
  std::chrono::milliseconds deadline_;
  std::unique_ptr<v1::Index::Stub> stub_;
};

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_INDEX_CLIENT_H_
