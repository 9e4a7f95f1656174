#pragma once
// A minimal IPv4 UDP socket (POSIX) for the SCR protocol: bind, send to an address, receive with a
// time-out. Failures throw mapg::Error with the system's reason.

#include "mapg/core/error.hpp"

#include <arpa/inet.h>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstring>
#include <netdb.h>
#include <netinet/in.h>
#include <optional>
#include <poll.h>
#include <string>
#include <string_view>
#include <sys/socket.h>
#include <unistd.h>

namespace mapg::torcs {

/// An IPv4 address and port.
struct UdpEndpoint {
  sockaddr_in address{};

  [[nodiscard]] std::uint16_t port() const noexcept { return ntohs(address.sin_port); }
  [[nodiscard]] std::string str() const {
    char text[INET_ADDRSTRLEN] = {};
    ::inet_ntop(AF_INET, &address.sin_addr, text, sizeof text);
    return std::string(text) + ":" + std::to_string(port());
  }
  friend bool operator==(const UdpEndpoint& a, const UdpEndpoint& b) noexcept {
    return a.address.sin_addr.s_addr == b.address.sin_addr.s_addr && a.address.sin_port == b.address.sin_port;
  }

  /// Resolves `host` (a dotted address or a name) and `port`.
  static UdpEndpoint resolve(const std::string& host, std::uint16_t port) {
    UdpEndpoint e;
    e.address.sin_family = AF_INET;
    e.address.sin_port = htons(port);
    if (::inet_pton(AF_INET, host.c_str(), &e.address.sin_addr) == 1) return e;
    addrinfo hints{};
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_DGRAM;
    addrinfo* found = nullptr;
    if (::getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || found == nullptr) {
      fail("torcs.UdpEndpoint", "cannot resolve host '", host, "'");
    }
    e.address.sin_addr = reinterpret_cast<sockaddr_in*>(found->ai_addr)->sin_addr;
    ::freeaddrinfo(found);
    return e;
  }
};

/// A received datagram and who sent it.
struct Datagram {
  std::string data;
  UdpEndpoint from;
};

/// An owned UDP socket. Move-only; closes on destruction.
class UdpSocket {
public:
  UdpSocket() : fd_(::socket(AF_INET, SOCK_DGRAM, 0)) {
    if (fd_ < 0) fail("torcs.UdpSocket", "socket() failed: ", std::strerror(errno));
  }
  ~UdpSocket() {
    if (fd_ >= 0) ::close(fd_);
  }
  UdpSocket(UdpSocket&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  UdpSocket& operator=(UdpSocket&& other) noexcept {
    if (this != &other) {
      if (fd_ >= 0) ::close(fd_);
      fd_ = other.fd_;
      other.fd_ = -1;
    }
    return *this;
  }
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  /// Binds to `host:port`; port 0 picks a free port (read it back with `local_port()`).
  void bind(const std::string& host, std::uint16_t port) {
    const UdpEndpoint e = UdpEndpoint::resolve(host, port);
    const int yes = 1;
    ::setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
    if (::bind(fd_, reinterpret_cast<const sockaddr*>(&e.address), sizeof e.address) != 0) {
      fail("torcs.UdpSocket", "cannot bind ", host, ":", port, ": ", std::strerror(errno));
    }
  }

  [[nodiscard]] std::uint16_t local_port() const {
    sockaddr_in a{};
    socklen_t n = sizeof a;
    if (::getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &n) != 0) {
      fail("torcs.UdpSocket", "getsockname() failed: ", std::strerror(errno));
    }
    return ntohs(a.sin_port);
  }

  void send_to(std::string_view data, const UdpEndpoint& to) {
    const auto sent = ::sendto(fd_, data.data(), data.size(), 0, reinterpret_cast<const sockaddr*>(&to.address),
                               sizeof to.address);
    if (sent < 0) fail("torcs.UdpSocket", "sendto ", to.str(), " failed: ", std::strerror(errno));
  }

  /// Waits up to `timeout` for one datagram; nullopt if none came in time.
  std::optional<Datagram> receive(std::chrono::microseconds timeout) {
    pollfd p{fd_, POLLIN, 0};
    const auto ms = static_cast<int>(std::max<std::int64_t>(0, (timeout.count() + 999) / 1000));
    int ready = 0;
    do {
      ready = ::poll(&p, 1, ms);
    } while (ready < 0 && errno == EINTR);
    if (ready < 0) fail("torcs.UdpSocket", "poll() failed: ", std::strerror(errno));
    if (ready == 0) return std::nullopt;
    Datagram d;
    d.data.resize(65536);
    socklen_t n = sizeof d.from.address;
    const auto got = ::recvfrom(fd_, d.data.data(), d.data.size(), 0, reinterpret_cast<sockaddr*>(&d.from.address), &n);
    if (got < 0) fail("torcs.UdpSocket", "recvfrom() failed: ", std::strerror(errno));
    d.data.resize(static_cast<std::size_t>(got));
    return d;
  }

private:
  int fd_ = -1;
};

}  // namespace mapg::torcs
