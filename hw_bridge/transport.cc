#include "hw_bridge/transport.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "hw_bridge/fault_proxy.h"

namespace ttsim::hwb {

// ---------------------------------------------------------------- LockstepClock
void LockstepClock::sleepUntil(TimeNs t) {
  advanceUntil(t, [] { return false; });
}

std::size_t LockstepClock::every(TimeNs first_ns, TimeNs period_ns, std::function<void(TimeNs)> fn) {
  if (period_ns <= 0) throw std::invalid_argument("LockstepClock::every: period must be > 0");
  tasks_.push_back({std::max(first_ns, now_), period_ns, std::move(fn), true});
  return tasks_.size() - 1;
}

void LockstepClock::stop(std::size_t task) { tasks_.at(task).live = false; }

TimeNs LockstepClock::nextTask() const {
  TimeNs t = kTimeNever;
  for (const auto& k : tasks_) {
    if (k.live) t = std::min(t, k.next);
  }
  return t;
}

void LockstepClock::advanceUntil(TimeNs t, const std::function<bool()>& wake) {
  for (;;) {
    const TimeNs next = nextTask();
    if (next > t) break;
    now_ = next;
    for (std::size_t i = 0; i < tasks_.size(); ++i) {
      if (tasks_[i].live && tasks_[i].next == now_) {
        tasks_[i].next += tasks_[i].period;
        tasks_[i].fn(now_);
      }
    }
    if (wake()) return;
  }
  if (t > now_) now_ = t;
}

// ---------------------------------------------------------------- memory transports
void MemoryPipe::push(const std::string& bytes) {
  auto insert = [&](TimeNs at, std::string b) {
    Item it{at, order_++, std::move(b)};
    auto pos = std::upper_bound(q_.begin(), q_.end(), it, [](const Item& a, const Item& b) {
      return a.at != b.at ? a.at < b.at : a.order < b.order;
    });
    q_.insert(pos, std::move(it));
  };
  const TimeNs now = clock_.now();
  if (!proxy_) {
    insert(now, bytes);
    return;
  }
  for (auto& out : proxy_->process(bytes, now)) insert(now + out.delay_ns, std::move(out.bytes));
}

bool MemoryPipe::pop(std::string& out) {
  if (q_.empty() || q_.front().at > clock_.now()) return false;
  out = std::move(q_.front().bytes);
  q_.pop_front();
  ++delivered_;
  return true;
}

TimeNs MemoryPipe::nextDelivery() const { return q_.empty() ? kTimeNever : q_.front().at; }

bool MemoryPort::wait(TimeNs until_ns) {
  LockstepClock& clock = in_.clock();
  for (;;) {
    if (in_.readable()) return true;
    if (clock.now() >= until_ns) return false;
    const TimeNs t = std::min(until_ns, in_.nextDelivery());
    clock.advanceUntil(t, [&] { return in_.readable(); });
  }
}

struct MemoryStream::Shared {
  std::string to_a, to_b;
  bool open = true;
};

namespace {
class MemoryStreamEnd final : public StreamChannel {
 public:
  MemoryStreamEnd(std::shared_ptr<void> keep, std::string* in, std::string* out, bool* open,
                  LockstepClock& clock)
      : keep_(std::move(keep)), in_(in), out_(out), open_(open), clock_(clock) {}
  ~MemoryStreamEnd() override { close(); }
  void send(const std::string& frame) override {
    if (*open_) out_->append(frame);
  }
  bool poll(std::string& buffer) override {
    buffer.append(*in_);
    in_->clear();
    return *open_;
  }
  bool wait(TimeNs until_ns) override {
    for (;;) {
      if (!in_->empty() || !*open_) return true;
      if (clock_.now() >= until_ns) return false;
      clock_.advanceUntil(until_ns, [&] { return !in_->empty() || !*open_; });
    }
  }
  void close() override { *open_ = false; }

 private:
  std::shared_ptr<void> keep_;
  std::string* in_;
  std::string* out_;
  bool* open_;
  LockstepClock& clock_;
};
}  // namespace

MemoryStream::MemoryStream(LockstepClock& clock) : s_(std::make_shared<Shared>()), clock_(clock) {}

std::unique_ptr<StreamChannel> MemoryStream::endA() {
  return std::make_unique<MemoryStreamEnd>(s_, &s_->to_a, &s_->to_b, &s_->open, clock_);
}
std::unique_ptr<StreamChannel> MemoryStream::endB() {
  return std::make_unique<MemoryStreamEnd>(s_, &s_->to_b, &s_->to_a, &s_->open, clock_);
}

// ---------------------------------------------------------------- sockets
namespace {

sockaddr_in address(const std::string& host, std::uint16_t port) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(port);
  if (inet_pton(AF_INET, host.c_str(), &a.sin_addr) != 1) {
    throw std::runtime_error("hw_bridge: '" + host + "' is not an IPv4 address");
  }
  return a;
}

std::string errnoText(const std::string& what) { return what + ": " + std::strerror(errno); }

std::uint16_t boundPort(int fd) {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

// ppoll until readable or until `until_ns` on CLOCK_MONOTONIC.
bool pollUntil(int fd, TimeNs until_ns) {
  MonotonicClock clock;
  for (;;) {
    const TimeNs left = until_ns - clock.now();
    if (left <= 0) {
      pollfd p{fd, POLLIN, 0};
      return ::poll(&p, 1, 0) > 0;
    }
    timespec ts{static_cast<time_t>(left / kNsPerSecond), static_cast<long>(left % kNsPerSecond)};
    pollfd p{fd, POLLIN, 0};
    const int r = ::ppoll(&p, 1, &ts, nullptr);
    if (r > 0) return true;
    if (r < 0 && errno != EINTR) return false;
  }
}

}  // namespace

UdpPort::UdpPort(const std::string& bind_host, std::uint16_t bind_port) {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(errnoText("hw_bridge: UDP socket"));
  // A few messages' worth: newest-wins needs no backlog (the kernel rounds this up).
  const int rcvbuf = 16 * 1024;
  setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &rcvbuf, sizeof rcvbuf);
  const sockaddr_in a = address(bind_host, bind_port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    const std::string msg = errnoText("hw_bridge: cannot bind UDP " + bind_host + ":" +
                                      std::to_string(bind_port));
    ::close(fd_);
    throw std::runtime_error(msg);
  }
  port_ = boundPort(fd_);
}

UdpPort::~UdpPort() {
  if (fd_ >= 0) ::close(fd_);
}

void UdpPort::connectTo(const std::string& host, std::uint16_t port) {
  const sockaddr_in a = address(host, port);
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    throw std::runtime_error(errnoText("hw_bridge: UDP connect " + host + ":" + std::to_string(port)));
  }
  connected_ = true;
}

void UdpPort::disconnect() {
  sockaddr a{};
  a.sa_family = AF_UNSPEC;
  ::connect(fd_, &a, sizeof a);
  connected_ = false;
}

void UdpPort::send(const std::string& bytes) {
  if (!connected_) return;
  // ECONNREFUSED (the peer's port is closed) and a full buffer are losses, not errors:
  // cyclic data is never retransmitted.
  if (::send(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT) < 0) ++send_errors_;
}

bool UdpPort::recv(std::string& out) {
  char buf[4096];
  for (;;) {
    const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n >= 0) {
      out.assign(buf, static_cast<std::size_t>(n));
      return true;
    }
    // A pending ICMP error on a connected socket surfaces here once; keep reading.
    if (errno == ECONNREFUSED || errno == EINTR) continue;
    return false;
  }
}

bool UdpPort::wait(TimeNs until_ns) { return pollUntil(fd_, until_ns); }

TcpChannel::TcpChannel(int fd) : fd_(fd) {
  const int one = 1, idle = 1, intvl = 1, cnt = 3;
  setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  setsockopt(fd_, SOL_SOCKET, SO_KEEPALIVE, &one, sizeof one);
  setsockopt(fd_, IPPROTO_TCP, TCP_KEEPIDLE, &idle, sizeof idle);
  setsockopt(fd_, IPPROTO_TCP, TCP_KEEPINTVL, &intvl, sizeof intvl);
  setsockopt(fd_, IPPROTO_TCP, TCP_KEEPCNT, &cnt, sizeof cnt);
  const int flags = fcntl(fd_, F_GETFL, 0);
  fcntl(fd_, F_SETFL, flags | O_NONBLOCK);
}

std::unique_ptr<TcpChannel> TcpChannel::connect(const std::string& host, std::uint16_t port,
                                                TimeNs timeout_ns) {
  const sockaddr_in a = address(host, port);
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd < 0) throw std::runtime_error(errnoText("hw_bridge: TCP socket"));
  const std::string where = host + ":" + std::to_string(port);
  if (::connect(fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0) {
    if (errno != EINPROGRESS) {
      const std::string msg = errnoText("hw_bridge: cannot connect to " + where);
      ::close(fd);
      throw std::runtime_error(msg);
    }
    pollfd p{fd, POLLOUT, 0};
    const int r = ::poll(&p, 1, static_cast<int>(timeout_ns / 1'000'000));
    int err = 0;
    socklen_t len = sizeof err;
    getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len);
    if (r <= 0 || err != 0) {
      ::close(fd);
      throw std::runtime_error("hw_bridge: cannot connect to " + where + ": " +
                               (r <= 0 ? std::string("timed out") : std::strerror(err)));
    }
  }
  return std::make_unique<TcpChannel>(fd);
}

TcpChannel::~TcpChannel() { close(); }

void TcpChannel::send(const std::string& frame) {
  std::size_t off = 0;
  while (open_ && off < frame.size()) {
    const ssize_t n = ::send(fd_, frame.data() + off, frame.size() - off, MSG_NOSIGNAL);
    if (n > 0) {
      off += static_cast<std::size_t>(n);
    } else if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
      pollfd p{fd_, POLLOUT, 0};
      ::poll(&p, 1, 100);
    } else {
      open_ = false;
    }
  }
}

bool TcpChannel::poll(std::string& buffer) {
  char buf[4096];
  while (open_) {
    const ssize_t n = ::recv(fd_, buf, sizeof buf, MSG_DONTWAIT);
    if (n > 0) {
      buffer.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0) {
      open_ = false;
    } else if (errno == EAGAIN || errno == EWOULDBLOCK) {
      break;
    } else if (errno != EINTR) {
      open_ = false;
    }
  }
  return open_;
}

bool TcpChannel::wait(TimeNs until_ns) { return !open_ || pollUntil(fd_, until_ns); }

void TcpChannel::close() {
  if (fd_ >= 0) {
    ::close(fd_);
    fd_ = -1;
  }
  open_ = false;
}

std::string TcpChannel::peerHost() const {
  sockaddr_in a{};
  socklen_t len = sizeof a;
  if (fd_ < 0 || getpeername(fd_, reinterpret_cast<sockaddr*>(&a), &len) != 0) return "127.0.0.1";
  char buf[INET_ADDRSTRLEN];
  inet_ntop(AF_INET, &a.sin_addr, buf, sizeof buf);
  return buf;
}

TcpListener::TcpListener(const std::string& bind_host, std::uint16_t port) {
  fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw std::runtime_error(errnoText("hw_bridge: TCP socket"));
  const int one = 1;
  setsockopt(fd_, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  const sockaddr_in a = address(bind_host, port);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&a), sizeof a) != 0 || ::listen(fd_, 4) != 0) {
    const std::string msg =
        errnoText("hw_bridge: cannot listen on TCP " + bind_host + ":" + std::to_string(port));
    ::close(fd_);
    throw std::runtime_error(msg);
  }
  port_ = boundPort(fd_);
}

TcpListener::~TcpListener() {
  if (fd_ >= 0) ::close(fd_);
}

std::unique_ptr<TcpChannel> TcpListener::accept() {
  const int fd = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
  if (fd < 0) return nullptr;
  return std::make_unique<TcpChannel>(fd);
}

}  // namespace ttsim::hwb
