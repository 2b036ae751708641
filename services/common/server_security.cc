#include "services/common/server_security.h"

#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/x509.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace radish {
namespace {

// Reads a PEM file and checks it holds at least one PEM block, so a wrong
// path or file is named at start-up rather than failing every handshake.
absl::StatusOr<std::string> ReadPem(const std::string& path,
                                    const std::string& flag) {
  absl::StatusOr<std::string> pem = ReadSecretFile(path, flag);
  if (!pem.ok()) return pem.status();
  if (!absl::StrContains(*pem, "-----BEGIN ")) {
    return absl::InvalidArgumentError(
        absl::StrCat(flag, " ", path, ": not a PEM file (no -----BEGIN line)"));
  }
  return pem;
}

// OpenSSL's reason for the last failure, or `fallback`.
std::string OpenSslError(absl::string_view fallback) {
  const unsigned long code = ERR_peek_last_error();  // NOLINT(runtime/int)
  ERR_clear_error();
  if (code == 0) return std::string(fallback);
  const char* reason = ERR_reason_error_string(code);
  return reason ? reason : std::string(fallback);
}

// Refuses to prompt for a passphrase on the terminal.
int NoPassphrase(char*, int, int, void*) { return -1; }

struct BioFree {
  void operator()(BIO* b) const { BIO_free(b); }
};
struct X509Free {
  void operator()(X509* x) const { X509_free(x); }
};
struct KeyFree {
  void operator()(EVP_PKEY* k) const { EVP_PKEY_free(k); }
};
using Bio = std::unique_ptr<BIO, BioFree>;

Bio MemoryBio(const std::string& pem) {
  return Bio(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
}

// The first certificate of `pem`, after checking every one parses: gRPC
// would otherwise fail the server's start with no word on which file.
absl::StatusOr<std::unique_ptr<X509, X509Free>> ParseCertificates(
    const std::string& pem, const std::string& flag, const std::string& path) {
  ERR_clear_error();
  Bio bio = MemoryBio(pem);
  std::unique_ptr<X509, X509Free> first;
  for (int n = 0;; ++n) {
    std::unique_ptr<X509, X509Free> cert(
        PEM_read_bio_X509(bio.get(), nullptr, NoPassphrase, nullptr));
    if (cert == nullptr) {
      // The end of the input is an error too; it is fine after one.
      const unsigned long e = ERR_peek_last_error();  // NOLINT(runtime/int)
      if (n > 0 && ERR_GET_REASON(e) == PEM_R_NO_START_LINE) {
        ERR_clear_error();
        return first;
      }
      return absl::InvalidArgumentError(absl::StrCat(
          flag, " ", path, ": certificate ", n + 1,
          " is not a readable PEM certificate: ", OpenSslError("unknown")));
    }
    if (!first) first = std::move(cert);
  }
}

absl::StatusOr<std::unique_ptr<EVP_PKEY, KeyFree>> ParsePrivateKey(
    const std::string& pem, const std::string& flag, const std::string& path) {
  ERR_clear_error();
  Bio bio = MemoryBio(pem);
  std::unique_ptr<EVP_PKEY, KeyFree> key(
      PEM_read_bio_PrivateKey(bio.get(), nullptr, NoPassphrase, nullptr));
  if (key == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat(
        flag, " ", path,
        ": holds no readable PEM private key (an unencrypted PRIVATE KEY "
        "block): ",
        OpenSslError("unknown")));
  }
  return key;
}

}  // namespace

absl::Status CheckTlsFiles(const TlsFiles& tls, const std::string& cert_pem,
                           const std::string& key_pem,
                           const std::string& client_ca_pem) {
  absl::StatusOr<std::unique_ptr<X509, X509Free>> cert =
      ParseCertificates(cert_pem, "--tls_cert", tls.cert);
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::unique_ptr<EVP_PKEY, KeyFree>> key =
      ParsePrivateKey(key_pem, "--tls_key", tls.key);
  if (!key.ok()) return key.status();
  ERR_clear_error();
  if (X509_check_private_key(cert->get(), key->get()) != 1) {
    ERR_clear_error();
    return absl::InvalidArgumentError(absl::StrCat(
        "--tls_key ", tls.key, " does not match the certificate in --tls_cert ",
        tls.cert, " (the first certificate of the file must be the server's)"));
  }
  if (!tls.client_ca.empty()) {
    absl::StatusOr<std::unique_ptr<X509, X509Free>> ca =
        ParseCertificates(client_ca_pem, "--tls_client_ca", tls.client_ca);
    if (!ca.ok()) return ca.status();
  }
  return absl::OkStatus();
}

absl::StatusOr<std::string> ReadSecretFile(const std::string& path,
                                           const std::string& flag) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    return absl::NotFoundError(
        absl::StrCat(flag, " ", path, ": cannot open: ", std::strerror(error)));
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) {
    return absl::DataLossError(absl::StrCat(flag, " ", path, ": read failed"));
  }
  return ss.str();
}

absl::StatusOr<std::shared_ptr<grpc::ServerCredentials>> BuildServerCredentials(
    const TlsFiles& tls) {
  if (!tls.enabled()) {
    if (!tls.client_ca.empty()) {
      return absl::InvalidArgumentError(
          "--tls_client_ca needs --tls_cert and --tls_key (client "
          "certificates are checked only over TLS)");
    }
    return grpc::InsecureServerCredentials();
  }
  if (tls.cert.empty() || tls.key.empty()) {
    return absl::InvalidArgumentError(
        "--tls_cert and --tls_key go together: give both or neither");
  }
  absl::StatusOr<std::string> cert = ReadPem(tls.cert, "--tls_cert");
  if (!cert.ok()) return cert.status();
  absl::StatusOr<std::string> key = ReadPem(tls.key, "--tls_key");
  if (!key.ok()) return key.status();

  std::string ca;
  if (!tls.client_ca.empty()) {
    absl::StatusOr<std::string> pem = ReadPem(tls.client_ca, "--tls_client_ca");
    if (!pem.ok()) return pem.status();
    ca = *std::move(pem);
  }
  if (absl::Status s = CheckTlsFiles(tls, *cert, *key, ca); !s.ok()) return s;

  grpc::SslServerCredentialsOptions options;
  options.pem_key_cert_pairs.push_back({*std::move(key), *std::move(cert)});
  if (!tls.client_ca.empty()) {
    options.pem_root_certs = std::move(ca);
    options.client_certificate_request =
        GRPC_SSL_REQUEST_AND_REQUIRE_CLIENT_CERTIFICATE_AND_VERIFY;
  }
  return grpc::SslServerCredentials(options);
}

bool IsLoopbackListenAddress(const std::string& listen) {
  std::string host = listen;
  if (absl::StartsWith(host, "[")) {  // [::1]:50051
    const size_t end = host.find(']');
    host = end == std::string::npos ? "" : host.substr(1, end - 1);
  } else if (const size_t colon = host.rfind(':'); colon != std::string::npos) {
    host = host.substr(0, colon);
  }
  if (host == "localhost" || host == "::1") return true;
  std::vector<std::string> octets = absl::StrSplit(host, '.');
  int first = 0;
  return octets.size() == 4 && absl::SimpleAtoi(octets[0], &first) &&
         first == 127;
}

}  // namespace radish
