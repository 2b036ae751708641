// What every CLI client of a radish service shares: its channel and the
// errors a person can act on when the service is down or slow.
#ifndef RADISH_CLIENTS_RADISH_RPC_CHANNEL_H_
#define RADISH_CLIENTS_RADISH_RPC_CHANNEL_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <utility>

#include "absl/status/status.h"

namespace radish::cli {

// How a channel proves who it talks to and who is calling. All empty:
// plaintext and no token, as the loopback defaults expect.
struct ChannelSecurity {
  std::string root_certs;   // PEM CA of the server; not empty: TLS
  std::string client_cert;  // PEM chain and key: a client certificate
  std::string client_key;
  std::string server_name;  // checked against the certificate, not the host
  std::string token;        // sent as `authorization: Bearer <token>`
};

// A channel to `address` with the given message size limits, TLS when
// `security.root_certs` is set, and the token on every call when set.
std::shared_ptr<grpc::Channel> MakeChannel(
    const std::string& address, int max_send_bytes, int max_receive_bytes,
    const ChannelSecurity& security = {});

// UNAVAILABLE and DEADLINE_EXCEEDED name the service, its address and what to
// do (start `service --listen ADDR` or pass `--flag`); other codes pass
// through with the server's message.
absl::Status ExplainRpcError(const grpc::Status& status,
                             const std::string& service,
                             const std::string& address,
                             const std::string& flag);

// One bidirectional stream with its own deadline (a long ingest needs more
// than one call's worth). Write() may be called from one thread while Read()
// is called from another: gRPC's synchronous streams allow one writer and
// one reader at a time.
template <typename Request, typename Response>
class ClientStream {
 public:
  using Explain = std::function<absl::Status(const grpc::Status&)>;
  using ReaderWriter = grpc::ClientReaderWriter<Request, Response>;

  // `open` starts the call on the context it is given (a stub's method);
  // `explain` turns its final status into the error a person reads.
  ClientStream(
      std::chrono::milliseconds deadline,
      const std::function<std::unique_ptr<ReaderWriter>(grpc::ClientContext*)>&
          open,
      Explain explain)
      : explain_(std::move(explain)) {
    ctx_.set_deadline(std::chrono::system_clock::now() + deadline);
    stream_ = open(&ctx_);
  }

  // False once the stream is broken; Finish() then says why.
  bool Write(const Request& request) { return stream_->Write(request); }
  bool WritesDone() { return stream_->WritesDone(); }
  // False once the server has sent every response (or the stream failed).
  bool Read(Response* response) { return stream_->Read(response); }
  // After Read() returned false: the stream's status, explained.
  absl::Status Finish() {
    grpc::Status s = stream_->Finish();
    if (!s.ok()) return explain_(s);
    return absl::OkStatus();
  }

 private:
  const Explain explain_;
  grpc::ClientContext ctx_;
  std::unique_ptr<ReaderWriter> stream_;
};

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_RPC_CHANNEL_H_
