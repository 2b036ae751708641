#include "clients/radish/rpc_channel.h"

#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "clients/radish/bearer_token_interceptor.h"
#include "services/common/status_to_grpc.h"

namespace radish::cli {

std::shared_ptr<grpc::Channel> MakeChannel(const std::string& address,
                                           int max_send_bytes,
                                           int max_receive_bytes,
                                           const ChannelSecurity& security) {
  grpc::ChannelArguments args;
  args.SetMaxSendMessageSize(max_send_bytes);
  args.SetMaxReceiveMessageSize(max_receive_bytes);
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  if (security.root_certs.empty()) {
    credentials = grpc::InsecureChannelCredentials();
  } else {
    grpc::SslCredentialsOptions tls;
    tls.pem_root_certs = security.root_certs;
    tls.pem_cert_chain = security.client_cert;
    tls.pem_private_key = security.client_key;
    credentials = grpc::SslCredentials(tls);
    if (!security.server_name.empty()) {
      args.SetSslTargetNameOverride(security.server_name);
    }
  }
  std::vector<
      std::unique_ptr<grpc::experimental::ClientInterceptorFactoryInterface>>
      interceptors;
  if (!security.token.empty()) {
    interceptors.push_back(
        std::make_unique<BearerTokenInterceptorFactory>(security.token));
  }
  return grpc::experimental::CreateCustomChannelWithInterceptors(
      address, credentials, args, std::move(interceptors));
}

absl::Status ExplainRpcError(const grpc::Status& status,
                             const std::string& service,
                             const std::string& address,
                             const std::string& flag) {
  // The server's own UNAVAILABLE (a bulk load running) is no unreachable
  // server: its message says what to do.
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE &&
      ErrorReasonOf(FromGrpcStatus(status)) ==
          index::ErrorReason::kBulkLoadInProgress) {
    return FromGrpcStatus(status);
  }
  if (status.error_code() == grpc::StatusCode::UNAVAILABLE) {
    return absl::UnavailableError(absl::StrCat(
        "cannot reach ", service, " at ", address, " (", status.error_message(),
        "); start it with `", service, " --listen ", address, "` or pass --",
        flag, " HOST:PORT (and --tls_ca FILE if it serves TLS)"));
  }
  if (status.error_code() == grpc::StatusCode::UNAUTHENTICATED) {
    return absl::UnauthenticatedError(absl::StrCat(
        service, " at ", address, " refused the call: ", status.error_message(),
        "; pass --token_file FILE or set RADISH_TOKEN"));
  }
  if (status.error_code() == grpc::StatusCode::DEADLINE_EXCEEDED) {
    return absl::DeadlineExceededError(absl::StrCat(
        service, " at ", address, " did not answer in time (",
        status.error_message(), "); raise --deadline_s or check the server"));
  }
  return FromGrpcStatus(status);
}

}  // namespace radish::cli
