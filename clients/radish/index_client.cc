#include "clients/radish/index_client.h"

#include <grpcpp/grpcpp.h>

#include "absl/strings/str_cat.h"
#include "clients/radish/rpc_channel.h"
#include "services/common/status_to_grpc.h"

namespace radish::cli {

IndexClient::IndexClient(std::string address,
                         std::chrono::milliseconds deadline,
                         const ChannelSecurity& security)
    : address_(std::move(address)), deadline_(deadline) {
  stub_ =
      v1::Index::NewStub(MakeChannel(address_, 64 << 20, 64 << 20, security));
}

absl::Status IndexClient::Explain(const grpc::Status& status) const {
  return ExplainRpcError(status, "radish-index", address_, "index");
}

void IndexClient::SetDeadline(grpc::ClientContext* ctx) const {
  ctx->set_deadline(std::chrono::system_clock::now() + deadline_);
}

absl::StatusOr<v1::StatsResponse> IndexClient::Stats() {
  grpc::ClientContext ctx;
  SetDeadline(&ctx);
  v1::StatsResponse response;
  grpc::Status s = stub_->Stats(&ctx, v1::StatsRequest(), &response);
  if (!s.ok()) return Explain(s);
  return response;
}

absl::StatusOr<v1::GetResponse> IndexClient::Get(const std::string& id) {
  grpc::ClientContext ctx;
  SetDeadline(&ctx);
  v1::GetRequest request;
  request.set_id(id);
  v1::GetResponse response;
  grpc::Status s = stub_->Get(&ctx, request, &response);
  if (!s.ok()) return Explain(s);
  return response;
}

absl::StatusOr<v1::ListResponse> IndexClient::List(const std::string& after,
                                                   uint32_t limit,
                                                   bool with_descriptors) {
  grpc::ClientContext ctx;
  SetDeadline(&ctx);
  v1::ListRequest request;
  request.set_after(after);
  request.set_limit(limit);
  request.set_with_descriptors(with_descriptors);
  v1::ListResponse response;
  grpc::Status s = stub_->List(&ctx, request, &response);
  if (!s.ok()) return Explain(s);
  return response;
}

absl::StatusOr<uint64_t> IndexClient::Delete(
    const std::vector<std::string>& ids) {
  grpc::ClientContext ctx;
  SetDeadline(&ctx);
  v1::DeleteRequest request;
  for (const std::string& id : ids) request.add_ids(id);
  v1::DeleteResponse response;
  grpc::Status s = stub_->Delete(&ctx, request, &response);
  if (!s.ok()) return Explain(s);
  return response.deleted();
}

absl::Status IndexClient::Search(
    const v1::SearchRequest& request,
    const std::function<void(const v1::SearchResult&)>& on_result,
    const std::function<void(const v1::Ranking&)>& on_ranking) {
  grpc::ClientContext ctx;
  SetDeadline(&ctx);
  std::unique_ptr<grpc::ClientReader<v1::SearchResponse>> reader =
      stub_->Search(&ctx, request);
  v1::SearchResponse response;
  bool first = true;
  while (reader->Read(&response)) {
    if (first && on_ranking && response.has_ranking()) {
      on_ranking(response.ranking());
    }
    first = false;
    for (const v1::SearchResult& r : response.results()) on_result(r);
  }
  grpc::Status s = reader->Finish();
  if (!s.ok()) return Explain(s);
  return absl::OkStatus();
}

std::unique_ptr<IndexClient::InsertStream> IndexClient::OpenInsert(
    std::chrono::milliseconds deadline) {
  return std::make_unique<InsertStream>(
      deadline, [this](grpc::ClientContext* ctx) { return stub_->Insert(ctx); },
      [this](const grpc::Status& s) { return Explain(s); });
}

std::unique_ptr<IndexClient::SearchStream> IndexClient::OpenSearchStream(
    std::chrono::milliseconds deadline) {
  return std::make_unique<SearchStream>(
      deadline,
      [this](grpc::ClientContext* ctx) { return stub_->SearchStream(ctx); },
      [this](const grpc::Status& s) { return Explain(s); });
}

}  // namespace radish::cli
