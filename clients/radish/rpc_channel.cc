#include "clients/radish/rpc_channel.h"

#include "absl/strings/str_cat.h"
#include "services/common/status_to_grpc.h"

namespace radish::cli {

std::shared_ptr<grpc::Channel> MakeChannel(const std::string& address,
                                           int max_send_bytes,
                                           int max_receive_bytes) {
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(max_send_bytes);
  args.SetMaxReceiveMessageSize(max_receive_bytes);
  return grpc::CreateCustomChannel(address, grpc::InsecureChannelCredentials(),
                                   args);
}

absl::Status ExplainRpcError(const grpc::Status& status,
                             const std::string& service,
                             const std::string& address,
                             const std::string& flag) {
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
    return absl::UnavailableError(absl::StrCat(
        "cannot reach ", service, " at ", address, " (", status.error_message(),
        "); start it with `", service, " --listen ", address, "` or pass --",
        flag, " HOST:PORT"));
  }
  if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    return absl::DeadlineExceededError(absl::StrCat(
        service, " at ", address, " did not answer in time (",
        status.error_message(), "); raise --deadline_s or check the server"));
  }
  return FromGrpcStatus(status);
}

}  // namespace radish::cli
