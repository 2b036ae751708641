// Transport security of a radish server: TLS from PEM files, optionally with
// client certificates required and verified, or plaintext as before.
#ifndef RADISH_SERVICES_COMMON_SERVER_SECURITY_H_
#define RADISH_SERVICES_COMMON_SERVER_SECURITY_H_

#include <grpcpp/security/server_credentials.h>

#include <memory>
#include <string>

#include "absl/status/statusor.h"

namespace radish {

// PEM file paths (--tls_cert, --tls_key, --tls_client_ca). All empty:
// plaintext. cert and key go together; client_ca needs them and makes client
// certificates mandatory.
struct TlsFiles {
  std::string cert;
  std::string key;
  std::string client_ca;

  bool enabled() const { return !cert.empty() || !key.empty(); }
};

// The credentials for AddListeningPort. InvalidArgumentError naming the flag
// for a half-given pair or a client CA without a certificate; the file's
// error (naming the flag and path) for a file that cannot be read, holds no
// PEM block, or does not parse (CheckTlsFiles); a key that does not match
// the certificate names both files.
absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> BuildServerCredentials(
    const TlsFiles& tls);

// Parses the certificates of `cert_pem` and `client_ca_pem` (when
// tls.client_ca is set) and the private key of `key_pem`, and checks the key
// belongs to the first certificate; InvalidArgumentError naming the flag and
// path (from `tls`) otherwise. gRPC would only fail to start, with no word on
// why.
absl::Status CheckTlsFiles(const TlsFiles& tls, const std::string& cert_pem,
                           const std::string& key_pem,
                           const std::string& client_ca_pem);

// True when HOST of HOST:PORT is loopback (127.0.0.0/8, ::1, localhost), so
// what is sent in the clear never leaves the machine.
bool IsLoopbackListenAddress(const std::string& listen);

// A whole (small) file, for PEM and token files; `flag` names it in errors.
absl::StatusOr<std::string> ReadSecretFile(const std::string& path,
                                           const std::string& flag);

}  // namespace radish

#endif  // RADISH_SERVICES_COMMON_SERVER_SECURITY_H_
