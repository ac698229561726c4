// Transports of the bridge, behind two small interfaces so the same session code runs over
// real sockets (paced, wall clock) and over an in-memory network on manual time (the
// fault-matrix tests: deterministic, no sleep).
//
//   DatagramPort  — the cyclic stream: unreliable, unordered datagrams (UDP, or a MemoryLink
//                   through a FaultProxy).
//   StreamChannel — the control plane: reliable, ordered, length-framed messages (TCP, or an
//                   in-memory pipe); either end can close it, and the other end sees that.
//
// Both have wait(until): block until something is readable or the clock reaches `until`. A
// socket waits with ppoll on CLOCK_MONOTONIC; a memory transport advances its LockstepClock,
// which runs the scheduled tasks (the emulated robot's ticks) on the way.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "engine/pacer.h"
#include "engine/time.h"

namespace ttsim::hwb {

class DatagramPort {
 public:
  virtual ~DatagramPort() = default;
  virtual void send(const std::string& bytes) = 0;
  /// Non-blocking: one datagram into `out`, or false.
  virtual bool recv(std::string& out) = 0;
  /// Until readable (true) or `until_ns` on this port's clock (false).
  virtual bool wait(TimeNs until_ns) = 0;
};

class StreamChannel {
 public:
  virtual ~StreamChannel() = default;
  /// Send one message (framed by the caller). A closed channel drops it.
  virtual void send(const std::string& frame) = 0;
  /// Non-blocking: append whatever bytes arrived to `buffer`. false once the peer closed
  /// (after the last bytes were delivered).
  virtual bool poll(std::string& buffer) = 0;
  virtual bool wait(TimeNs until_ns) = 0;
  virtual void close() = 0;
};

// ---------------------------------------------------------------- manual time

/// A Clock whose time moves only when someone waits: sleepUntil(t) runs every scheduled task
/// due at or before t, in time order (ties in registration order), and stops at t.
class LockstepClock final : public Clock {
 public:
  explicit LockstepClock(TimeNs start_ns = 0) : now_(start_ns) {}
  TimeNs now() override { return now_; }
  void sleepUntil(TimeNs t) override;
  /// A task every `period_ns` from `first_ns`; returns its index (for stop()).
  std::size_t every(TimeNs first_ns, TimeNs period_ns, std::function<void(TimeNs)> fn);
  void stop(std::size_t task);
  /// Time of the next due task (kTimeNever if none).
  TimeNs nextTask() const;
  /// Run everything due up to `t` but return as soon as `wake()` says so after a task ran.
  void advanceUntil(TimeNs t, const std::function<bool()>& wake);

 private:
  struct Task {
    TimeNs next;
    TimeNs period;
    std::function<void(TimeNs)> fn;
    bool live;
  };
  TimeNs now_;
  std::deque<Task> tasks_;  // deque: a task may add tasks while it runs
};

class FaultProxy;

/// One direction of an in-memory datagram link: what is sent goes through an optional
/// FaultProxy (delay, loss, ...) and is readable at its delivery time.
class MemoryPipe {
 public:
  explicit MemoryPipe(LockstepClock& clock, FaultProxy* proxy = nullptr)
      : clock_(clock), proxy_(proxy) {}
  void setProxy(FaultProxy* proxy) { proxy_ = proxy; }
  void push(const std::string& bytes);
  bool pop(std::string& out);
  TimeNs nextDelivery() const;
  bool readable() const { return nextDelivery() <= clock_.now(); }
  LockstepClock& clock() { return clock_; }
  std::uint64_t delivered() const { return delivered_; }

 private:
  struct Item {
    TimeNs at;
    std::uint64_t order;
    std::string bytes;
  };
  LockstepClock& clock_;
  FaultProxy* proxy_;
  std::deque<Item> q_;   // sorted by (at, order)
  std::uint64_t order_ = 0, delivered_ = 0;
};

/// A DatagramPort sending into `out` and reading from `in`.
class MemoryPort final : public DatagramPort {
 public:
  MemoryPort(MemoryPipe& out, MemoryPipe& in) : out_(out), in_(in) {}
  void send(const std::string& bytes) override {
    if (!muted_) out_.push(bytes);
  }
  bool recv(std::string& out) override { return in_.pop(out); }
  bool wait(TimeNs until_ns) override;
  /// A dead peer: sends vanish.
  void setMuted(bool m) { muted_ = m; }

 private:
  MemoryPipe& out_;
  MemoryPipe& in_;
  bool muted_ = false;
};

/// Both ends of an in-memory reliable stream.
class MemoryStream {
 public:
  explicit MemoryStream(LockstepClock& clock);
  std::unique_ptr<StreamChannel> endA();
  std::unique_ptr<StreamChannel> endB();

 private:
  struct Shared;
  std::shared_ptr<Shared> s_;
  LockstepClock& clock_;
};

// ---------------------------------------------------------------- sockets (IPv4)

/// A UDP socket bound to `bind_host:bind_port` (0 = ephemeral), non-blocking, with a small
/// receive buffer so stale data cannot pile up; connect() it to the peer once known.
class UdpPort final : public DatagramPort {
 public:
  /// @throws std::runtime_error naming the address on failure.
  UdpPort(const std::string& bind_host, std::uint16_t bind_port);
  ~UdpPort() override;
  UdpPort(const UdpPort&) = delete;
  UdpPort& operator=(const UdpPort&) = delete;
  std::uint16_t localPort() const { return port_; }
  void connectTo(const std::string& host, std::uint16_t port);
  void disconnect();
  void send(const std::string& bytes) override;
  bool recv(std::string& out) override;
  bool wait(TimeNs until_ns) override;
  std::uint64_t sendErrors() const { return send_errors_; }

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
  bool connected_ = false;
  std::uint64_t send_errors_ = 0;
};

/// A connected TCP stream (TCP_NODELAY, keepalive 1/3/1 as libfranka).
class TcpChannel final : public StreamChannel {
 public:
  explicit TcpChannel(int fd);
  /// @throws std::runtime_error naming host:port if the connection fails.
  static std::unique_ptr<TcpChannel> connect(const std::string& host, std::uint16_t port,
                                             TimeNs timeout_ns);
  ~TcpChannel() override;
  void send(const std::string& frame) override;
  bool poll(std::string& buffer) override;
  bool wait(TimeNs until_ns) override;
  void close() override;
  std::string peerHost() const;

 private:
  int fd_;
  bool open_ = true;
};

/// A listening TCP socket; accept() is non-blocking.
class TcpListener {
 public:
  TcpListener(const std::string& bind_host, std::uint16_t port);
  ~TcpListener();
  std::uint16_t localPort() const { return port_; }
  std::unique_ptr<TcpChannel> accept();

 private:
  int fd_ = -1;
  std::uint16_t port_ = 0;
};

}  // namespace ttsim::hwb
