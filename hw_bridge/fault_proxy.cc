#include "hw_bridge/fault_proxy.h"

#include <cmath>
#include <algorithm>
#include <iterator>
#include <sstream>
#include <stdexcept>

#include "hw_bridge/wire.h"

namespace ttsim::hwb {
namespace {

void checkProbability(const char* name, double p) {
  if (!(p >= 0.0 && p <= 1.0)) {
    throw std::invalid_argument(std::string("impairment ") + name + " = " + std::to_string(p) +
                                ": expected a probability in [0, 1]");
  }
}

void check(const ImpairmentConfig& c) {
  checkProbability("loss", c.loss);
  checkProbability("burst_p", c.burst_p);
  checkProbability("burst_r", c.burst_r);
  checkProbability("reorder", c.reorder);
  checkProbability("duplicate", c.duplicate);
  checkProbability("corrupt", c.corrupt);
  if (c.delay_ns < 0 || c.jitter_ns < 0 || c.reorder_gap_ns < 0) {
    throw std::invalid_argument("impairment delays must be >= 0");
  }
  if (!std::isfinite(c.skew_ppm) || std::abs(c.skew_ppm) > 1e5) {
    throw std::invalid_argument("impairment skew_ppm = " + std::to_string(c.skew_ppm) +
                                ": expected a finite value within ±1e5");
  }
  for (const auto& b : c.blackouts) {
    if (b.start_ns < 0 || b.duration_ns <= 0) {
      throw std::invalid_argument("impairment blackout: expected start >= 0 and duration > 0");
    }
  }
}

TimeNs msToNs(double ms) { return static_cast<TimeNs>(std::llround(ms * 1e6)); }

}  // namespace

ImpairmentConfig parseImpairment(const std::string& text) {
  ImpairmentConfig c;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) continue;
    if (item == "normal") {
      c.jitter_normal = true;
      continue;
    }
    const auto eq = item.find('=');
    if (eq == std::string::npos) {
      throw std::invalid_argument("impairment '" + item + "': expected key=value");
    }
    const std::string key = item.substr(0, eq), value = item.substr(eq + 1);
    auto number = [&](const std::string& v) {
      std::size_t used = 0;
      double x = 0;
      try {
        x = std::stod(v, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != v.size() || v.empty()) {
        throw std::invalid_argument("impairment " + key + " = '" + v + "': expected a number");
      }
      return x;
    };
    if (key == "delay_ms") c.delay_ns = msToNs(number(value));
    else if (key == "jitter_ms") c.jitter_ns = msToNs(number(value));
    else if (key == "loss") c.loss = number(value);
    else if (key == "burst_p") c.burst_p = number(value);
    else if (key == "burst_r") c.burst_r = number(value);
    else if (key == "reorder") c.reorder = number(value);
    else if (key == "reorder_gap_ms") c.reorder_gap_ns = msToNs(number(value));
    else if (key == "duplicate") c.duplicate = number(value);
    else if (key == "corrupt") c.corrupt = number(value);
    else if (key == "skew_ppm") c.skew_ppm = number(value);
    else if (key == "blackout") {
      const auto plus = value.find('+');
      if (plus == std::string::npos) {
        throw std::invalid_argument("impairment blackout = '" + value +
                                    "': expected START_ms+DURATION_ms");
      }
      c.blackouts.push_back({msToNs(number(value.substr(0, plus))), msToNs(number(value.substr(plus + 1)))});
    } else {
      throw std::invalid_argument("impairment key '" + key +
                                  "': expected one of delay_ms, jitter_ms, normal, loss, burst_p, "
                                  "burst_r, reorder, reorder_gap_ms, duplicate, corrupt, "
                                  "skew_ppm, blackout");
    }
  }
  check(c);
  return c;
}

FaultProxy::FaultProxy(ImpairmentConfig config, RngStream rng)
    : config_(std::move(config)), rng_(rng) {
  check(config_);
}

void FaultProxy::setConfig(ImpairmentConfig config) {
  check(config);
  config_ = std::move(config);
}

std::vector<FaultProxy::Out> FaultProxy::process(const std::string& bytes, TimeNs now) {
  ++counters_.in;
  std::vector<Out> out;
  for (const auto& b : config_.blackouts) {
    if (now >= b.start_ns && now < b.start_ns + b.duration_ns) {
      ++counters_.blackout;
      return out;
    }
  }
  // Every random decision draws, whether or not it fires, so one knob never shifts another's
  // sequence of outcomes.
  const double u_loss = rng_.uniform(), u_ge = rng_.uniform(), u_dup = rng_.uniform(),
               u_cor = rng_.uniform(), u_re = rng_.uniform(), u_jit = rng_.uniform();
  const std::uint64_t bit = rng_.nextU64();
  const double n_jit = rng_.normal();
  if (u_loss < config_.loss) {
    ++counters_.lost;
    return out;
  }
  bad_ = bad_ ? !(u_ge < config_.burst_r) : (u_ge < config_.burst_p);
  if (bad_) {
    ++counters_.burst_lost;
    return out;
  }
  if (drop_next_ > 0) {
    --drop_next_;
    ++counters_.scripted;
    return out;
  }
  std::string b = bytes;
  if (config_.skew_ppm != 0.0) {
    Datagram d;
    if (decodeDatagram(b, d) == DecodeStatus::kOk) {
      const TimeNs t = d.header().send_time_ns();
      if (!have_skew_origin_) {
        have_skew_origin_ = true;
        skew_origin_ = t;
      }
      const double dt = static_cast<double>(t - skew_origin_);
      d.mutable_header()->set_send_time_ns(
          skew_origin_ + static_cast<TimeNs>(std::llround(dt * (1.0 + config_.skew_ppm * 1e-6))));
      b = encodeDatagram(d);
      ++counters_.skewed;
    }
  }
  if (u_cor < config_.corrupt && !b.empty()) {
    const std::uint64_t pos = bit % (8 * b.size());
    b[pos / 8] = static_cast<char>(b[pos / 8] ^ (1 << (pos % 8)));
    ++counters_.corrupted;
  }
  TimeNs delay = config_.delay_ns;
  if (config_.jitter_ns > 0) {
    delay += config_.jitter_normal
                 ? static_cast<TimeNs>(std::abs(n_jit) * static_cast<double>(config_.jitter_ns))
                 : static_cast<TimeNs>(u_jit * static_cast<double>(config_.jitter_ns));
  }
  if (u_re < config_.reorder) {
    delay += config_.reorder_gap_ns;
    ++counters_.reordered;
  }
  out.push_back({delay, b});
  if (u_dup < config_.duplicate) {
    out.push_back({delay, b});
    ++counters_.duplicated;
  }
  counters_.out += out.size();
  return out;
}

}  // namespace ttsim::hwb

namespace ttsim::hwb {

ImpairedPort::ImpairedPort(DatagramPort& inner, Clock& clock, FaultProxy* outgoing,
                           FaultProxy* incoming)
    : inner_(inner), clock_(clock), out_(outgoing), in_(incoming) {}

void ImpairedPort::insert(std::deque<Item>& q, TimeNs at, std::string bytes) {
  auto pos = q.end();
  while (pos != q.begin() && std::prev(pos)->at > at) --pos;
  q.insert(pos, Item{at, std::move(bytes)});
}

void ImpairedPort::flush() {
  const TimeNs now = clock_.now();
  while (!out_q_.empty() && out_q_.front().at <= now) {
    inner_.send(out_q_.front().bytes);
    out_q_.pop_front();
  }
  std::string b;
  while (inner_.recv(b)) {
    if (!in_) {
      insert(in_q_, now, b);
      continue;
    }
    for (auto& o : in_->process(b, now)) insert(in_q_, now + o.delay_ns, std::move(o.bytes));
  }
}

void ImpairedPort::send(const std::string& bytes) {
  const TimeNs now = clock_.now();
  if (!out_) {
    insert(out_q_, now, bytes);
  } else {
    for (auto& o : out_->process(bytes, now)) insert(out_q_, now + o.delay_ns, std::move(o.bytes));
  }
  flush();
}

bool ImpairedPort::recv(std::string& out) {
  flush();
  if (in_q_.empty() || in_q_.front().at > clock_.now()) return false;
  out = std::move(in_q_.front().bytes);
  in_q_.pop_front();
  return true;
}

bool ImpairedPort::wait(TimeNs until_ns) {
  for (;;) {
    flush();
    if (!in_q_.empty() && in_q_.front().at <= clock_.now()) return true;
    const TimeNs now = clock_.now();
    if (now >= until_ns) return false;
    TimeNs next = until_ns;
    if (!in_q_.empty()) next = std::min(next, in_q_.front().at);
    if (!out_q_.empty()) next = std::min(next, out_q_.front().at);
    inner_.wait(next);
  }
}

}  // namespace ttsim::hwb
