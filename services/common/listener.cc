#include "services/common/listener.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <utility>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "spdlog/spdlog.h"

namespace radish {
namespace {

absl::Status BadAddress(absl::string_view flag, absl::string_view address,
                        absl::string_view why) {
  return absl::InvalidArgumentError(
      absl::StrCat(flag, " ", address, ": ", why));
}

int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

// The highest the soft limit may go when the hard limit is unlimited.
uint64_t KernelFileLimit() {
  std::ifstream in("/proc/sys/fs/nr_open");
  uint64_t n = 0;
  if (in >> n && n > 0) return n;
  return 1 << 20;
}

absl::Status BindError(int error, const std::string& shown) {
  switch (error) {
    case EADDRINUSE:
      return absl::UnavailableError(absl::StrCat(
          "cannot listen on ", shown,
          ": address already in use (is another server listening there?)"));
    case EADDRNOTAVAIL:
      return absl::UnavailableError(
          absl::StrCat("cannot listen on ", shown,
                       ": not an address of this machine (use 0.0.0.0 or [::] "
                       "for every address)"));
    case EACCES:
      return absl::UnavailableError(
          absl::StrCat("cannot listen on ", shown,
                       ": permission denied (ports below 1024 need "
                       "CAP_NET_BIND_SERVICE)"));
    default:
      return absl::UnavailableError(
          absl::StrCat("cannot listen on ", shown, ": ", std::strerror(error)));
  }
}

// A listening socket on `addr`, or minus the errno of the step that failed.
int ListenOn(const sockaddr* addr, socklen_t len, bool wildcard6) {
  int fd =
      socket(addr->sa_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) return -errno;
  const int one = 1;
  // SO_REUSEADDR (a restart need not wait out TIME_WAIT), never
  // SO_REUSEPORT: a second server on the port must fail.
  setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
  if (addr->sa_family == AF_INET6) {
    // [::] takes IPv4 too; a specific IPv6 address only itself.
    const int v6only = wildcard6 ? 0 : 1;
    setsockopt(fd, IPPROTO_IPV6, IPV6_V6ONLY, &v6only, sizeof(v6only));
  }
  if (addr->sa_family != AF_UNIX) {
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
  }
  if (bind(fd, addr, len) != 0 || listen(fd, SOMAXCONN) != 0) {
    const int error = errno;
    close(fd);
    return -error;
  }
  return fd;
}

}  // namespace

absl::StatusOr<ListenAddress> ParseListenAddress(absl::string_view address,
                                                 absl::string_view flag) {
  ListenAddress out;
  if (absl::StartsWith(address, "unix:")) {
    out.unix_path = std::string(address.substr(5));
    if (out.unix_path.empty()) {
      return BadAddress(flag, address, "unix: needs a socket path");
    }
    if (out.unix_path.size() >= sizeof(sockaddr_un::sun_path)) {
      return BadAddress(flag, address, "the socket path is too long");
    }
    return out;
  }
  absl::string_view host, port;
  if (absl::StartsWith(address, "[")) {
    const size_t close = address.find(']');
    if (close == absl::string_view::npos) {
      return BadAddress(flag, address, "no ']' after the IPv6 address");
    }
    host = address.substr(1, close - 1);
    absl::string_view rest = address.substr(close + 1);
    if (!absl::StartsWith(rest, ":")) {
      return BadAddress(flag, address, "expected [IPV6]:PORT");
    }
    port = rest.substr(1);
    in6_addr a6;
    if (inet_pton(AF_INET6, std::string(host).c_str(), &a6) != 1) {
      return BadAddress(flag, address, "not an IPv6 address in the brackets");
    }
  } else {
    const size_t colon = address.rfind(':');
    if (colon == absl::string_view::npos) {
      return BadAddress(flag, address, "expected HOST:PORT");
    }
    host = address.substr(0, colon);
    port = address.substr(colon + 1);
    if (absl::StrContains(host, ':')) {
      return BadAddress(flag, address,
                        "an IPv6 address goes in brackets: [ADDR]:PORT");
    }
    if (host.empty()) {
      return BadAddress(flag, address,
                        "no host (0.0.0.0 or [::] for every address)");
    }
    // Digits and dots only: an IPv4 address, and it must be a valid one.
    if (std::all_of(host.begin(), host.end(), [](char c) {
          return absl::ascii_isdigit(static_cast<unsigned char>(c)) || c == '.';
        })) {
      in_addr a4;
      if (inet_pton(AF_INET, std::string(host).c_str(), &a4) != 1) {
        return BadAddress(flag, address, "not an IPv4 address");
      }
    }
  }
  int n = 0;
  if (port.empty() ||
      !std::all_of(port.begin(), port.end(),
                   [](char c) {
                     return absl::ascii_isdigit(static_cast<unsigned char>(c));
                   }) ||
      port.size() > 5 || !absl::SimpleAtoi(port, &n) || n < 1 || n > 65535) {
    return BadAddress(flag, address, "the port must be a number in 1..65535");
  }
  out.host = std::string(host);
  out.port = n;
  return out;
}

FileDescriptorLimit RaiseFileDescriptorLimit() {
  FileDescriptorLimit out;
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0) return out;
  out.before = out.soft = limit.rlim_cur;
  out.hard = limit.rlim_max;
  rlim_t target = limit.rlim_max;
  if (target == RLIM_INFINITY) {
    target = static_cast<rlim_t>(KernelFileLimit());
    out.hard = target;
  }
  if (limit.rlim_cur != RLIM_INFINITY && limit.rlim_cur < target) {
    limit.rlim_cur = target;
    if (setrlimit(RLIMIT_NOFILE, &limit) == 0) out.soft = target;
  }
  return out;
}

int ConnectionBudget(uint64_t soft_limit, int wanted) {
  const uint64_t reserve = std::max<uint64_t>(
      std::min<uint64_t>(64, soft_limit / 2), soft_limit / 8);
  const uint64_t budget =
      std::max<uint64_t>(soft_limit > reserve ? soft_limit - reserve : 0, 1);
  return static_cast<int>(
      std::min<uint64_t>(budget, static_cast<uint64_t>(std::max(wanted, 1))));
}

absl::StatusOr<std::unique_ptr<Listener>> Listener::Bind(
    const ListenAddress& address, const std::string& shown) {
  std::unique_ptr<Listener> listener(new Listener());
  if (!address.unix_path.empty()) {
    sockaddr_un un{};
    un.sun_family = AF_UNIX;
    std::strncpy(un.sun_path, address.unix_path.c_str(),
                 sizeof(un.sun_path) - 1);
    // A socket file nobody answers on is left over from a crash: reuse it.
    // One somebody answers on is in use.
    int probe = socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    if (probe >= 0) {
      const bool answered =
          connect(probe, reinterpret_cast<sockaddr*>(&un), sizeof(un)) == 0;
      close(probe);
      if (answered) return BindError(EADDRINUSE, shown);
      struct stat st;
      if (stat(un.sun_path, &st) == 0 && S_ISSOCK(st.st_mode)) {
        unlink(un.sun_path);
      }
    }
    const int fd =
        ListenOn(reinterpret_cast<sockaddr*>(&un), sizeof(un), false);
    if (fd < 0) return BindError(-fd, shown);
    listener->fds_.push_back(fd);
    listener->unix_path_ = address.unix_path;
  } else {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    addrinfo* found = nullptr;
    const std::string port = std::to_string(address.port);
    if (int rc =
            getaddrinfo(address.host.c_str(), port.c_str(), &hints, &found);
        rc != 0) {
      return absl::NotFoundError(
          absl::StrCat("cannot listen on ", shown, ": ", gai_strerror(rc)));
    }
    absl::Status first_error;
    for (addrinfo* ai = found; ai != nullptr; ai = ai->ai_next) {
      bool wildcard6 = false;
      if (ai->ai_family == AF_INET6) {
        const auto* a6 = reinterpret_cast<const sockaddr_in6*>(ai->ai_addr);
        wildcard6 = IN6_IS_ADDR_UNSPECIFIED(&a6->sin6_addr);
      }
      const int fd = ListenOn(ai->ai_addr, ai->ai_addrlen, wildcard6);
      if (fd >= 0) {
        listener->fds_.push_back(fd);
        continue;
      }
      const int error = -fd;
      // A name may resolve to a family this machine lacks; a taken port is
      // fatal wherever it is.
      if (error == EADDRINUSE || error == EACCES) {
        freeaddrinfo(found);
        return BindError(error, shown);
      }
      if (first_error.ok()) first_error = BindError(error, shown);
    }
    freeaddrinfo(found);
    if (listener->fds_.empty()) {
      return first_error.ok() ? BindError(EADDRNOTAVAIL, shown) : first_error;
    }
    listener->port_ = address.port;
  }
  if (pipe2(listener->wake_, O_CLOEXEC | O_NONBLOCK) != 0) {
    return absl::InternalError(absl::StrCat("pipe2: ", std::strerror(errno)));
  }
  listener->spare_fd_ = open("/dev/null", O_RDONLY | O_CLOEXEC);
  return listener;
}

Listener::~Listener() {
  Stop();
  if (wake_[0] >= 0) close(wake_[0]);
  if (wake_[1] >= 0) close(wake_[1]);
  if (spare_fd_ >= 0) close(spare_fd_);
}

void Listener::Serve(grpc::experimental::ExternalConnectionAcceptor* acceptor,
                     int max_connections, const std::string& name) {
  acceptor_ = acceptor;
  max_connections_ = std::max(max_connections, 1);
  name_ = name;
  thread_ = std::thread([this] { Loop(); });
}

void Listener::Stop() {
  if (thread_.joinable()) {
    const char byte = 1;
    (void)!write(wake_[1], &byte, 1);
    thread_.join();
  }
  for (int fd : fds_) close(fd);
  fds_.clear();
  if (!unix_path_.empty()) {
    unlink(unix_path_.c_str());
    unix_path_.clear();
  }
}

void Listener::Loop() {
  std::vector<pollfd> polled;
  for (int fd : fds_) polled.push_back({fd, POLLIN, 0});
  polled.push_back({wake_[0], POLLIN, 0});
  int64_t last_prune = NowNs();
  for (;;) {
    for (pollfd& p : polled) p.revents = 0;
    const int n = poll(polled.data(), polled.size(), /*timeout_ms=*/1000);
    if (n < 0 && errno != EINTR) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      continue;
    }
    if (polled.back().revents != 0) return;  // Stop()
    // Now and then, so open_connections() stays current while idle, and
    // the last of a burst of shed connections gets its log line.
    if (NowNs() - last_prune > 1'000'000'000) {
      Prune();
      LogShed("");
      last_prune = NowNs();
    }
    for (size_t i = 0; i + 1 < polled.size(); ++i) {
      if (polled[i].revents != 0) AcceptFrom(polled[i].fd);
    }
  }
}

void Listener::AcceptFrom(int listen_fd) {
  // A bounded batch, then back to poll: Stop() is never kept waiting.
  for (int batch = 0; batch < 256; ++batch) {
    int fd = accept4(listen_fd, nullptr, nullptr, SOCK_NONBLOCK | SOCK_CLOEXEC);
    if (fd < 0) {
      const int error = errno;
      if (error == EINTR || error == ECONNABORTED || error == EPROTO) continue;
      if (error == EAGAIN || error == EWOULDBLOCK) return;
      if (error == EMFILE || error == ENFILE) {
        // Out of descriptors: free the spare one to accept the connection
        // and close it at once, so it does not stay queued (and poll does
        // not spin on it), then take the spare back.
        if (spare_fd_ >= 0) {
          close(spare_fd_);
          spare_fd_ = -1;
          int shed = accept4(listen_fd, nullptr, nullptr, SOCK_CLOEXEC);
          if (shed >= 0) Shed(shed, "out of file descriptors");
          spare_fd_ = open("/dev/null", O_RDONLY | O_CLOEXEC);
          continue;
        }
        spare_fd_ = open("/dev/null", O_RDONLY | O_CLOEXEC);
      }
      // ENOBUFS, ENOMEM, or no spare descriptor: wait, and try again.
      spdlog::warn("{}: accept failed: {}; retrying", name_,
                   std::strerror(error));
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      return;
    }
    if (static_cast<int>(connections_.size()) >= max_connections_) Prune();
    if (static_cast<int>(connections_.size()) >= max_connections_) {
      Shed(fd, "--max_connections");
      continue;
    }
    struct stat st;
    if (fstat(fd, &st) != 0) {
      close(fd);
      continue;
    }
    const int one = 1;
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    connections_.push_back({fd, st.st_dev, st.st_ino});
    open_.store(static_cast<int>(connections_.size()));
    grpc::experimental::ExternalConnectionAcceptor::NewConnectionParameters p;
    p.listener_fd = listen_fd;
    p.fd = fd;  // gRPC owns it from here and closes it when the peer goes
    acceptor_->HandleNewConnection(&p);
  }
}

void Listener::Prune() {
  // gRPC says nothing when it closes a connection; a descriptor that no
  // longer names the same socket (closed, or since reused for another file
  // or connection, which has another inode) is gone.
  auto gone = [](const Connection& c) {
    struct stat st;
    return fstat(c.fd, &st) != 0 || st.st_dev != c.dev || st.st_ino != c.ino;
  };
  connections_.erase(
      std::remove_if(connections_.begin(), connections_.end(), gone),
      connections_.end());
  open_.store(static_cast<int>(connections_.size()));
}

void Listener::Shed(int fd, const char* why) {
  shed_.fetch_add(1);  // before the close the client may be watching for
  close(fd);
  ++shed_since_log_;
  last_shed_why_ = why;
  LogShed(why);
}

void Listener::LogShed(const char* why) {
  const int64_t now = NowNs();
  // One line per 10 s at most: a flood must not flood the log too.
  if (shed_since_log_ == 0 || now - last_shed_log_ns_ < 10'000'000'000) return;
  spdlog::warn(
      "{}: closed {} new connection(s) at once (last: {}): {} open, at most "
      "{} (--max_connections, within the file descriptor limit)",
      name_, shed_since_log_, *why ? why : last_shed_why_, connections_.size(),
      max_connections_);
  shed_since_log_ = 0;
  last_shed_log_ns_ = now;
}

}  // namespace radish
