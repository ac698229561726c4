#include "engine/simulation.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <map>
#include <sstream>

namespace ttsim {

std::string_view phaseName(Phase p) {
  switch (p) {
    case Phase::kPhysics: return "physics";
    case Phase::kSense: return "sense";
    case Phase::kDeliver: return "deliver";
    case Phase::kDecide: return "decide";
    case Phase::kActuate: return "actuate";
    case Phase::kRecord: return "record";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------
// Wiring

void Wiring::subscribe(std::string_view topic, TimeNs latency_ns, MessageHandler handler) {
  if (latency_ns < 0) throw std::logic_error("negative subscription latency");
  const std::uint32_t id = sim_->topicId(topic);
  sim_->topics_[id].subs.push_back({source_, latency_ns, std::move(handler)});
}

void Wiring::declareType(std::string_view topic, const std::string& full_type_name) {
  auto& t = sim_->topics_[sim_->topicId(topic)];
  if (t.type.empty()) {
    t.type = full_type_name;
  } else if (t.type != full_type_name) {
    throw std::logic_error("topic '" + t.name + "' carries " + t.type + ", not " +
                           full_type_name);
  }
}

// ---------------------------------------------------------------------------------------
// EngineContext

TimeNs EngineContext::now() const { return sim_->now_; }
std::uint32_t EngineContext::trial() const { return sim_->trial_; }
std::uint64_t EngineContext::seed() const { return sim_->config_.seed; }
const std::string& EngineContext::studyPhase() const { return sim_->phase_; }
bool EngineContext::learning() const { return sim_->learning_; }
const std::string& EngineContext::name() const {
  static const std::string kEngine = "engine";
  return source_ == 0 ? kEngine : sim_->components_[source_ - 1]->name();
}

RngStream& EngineContext::rng(std::string_view purpose) {
  for (auto& [p, s] : streams_) {
    if (p == purpose) return *s;
  }
  streams_.emplace_back(std::string(purpose),
                        std::make_unique<RngStream>(sim_->config_.seed, name(), purpose,
                                                    sim_->trial_));
  return *streams_.back().second;
}

TimerId EngineContext::scheduleAt(TimeNs t_ns, Phase phase, TimerHandler handler) {
  if (t_ns < sim_->now_) {
    throw std::logic_error(name() + ": timer at " + std::to_string(t_ns) +
                           " ns is before now (" + std::to_string(sim_->now_) + " ns)");
  }
  const TimerId id = sim_->timers_.size();
  sim_->timers_.push_back({std::move(handler), source_, phase, false, false, PeriodicGrid(1)});
  Simulation::Event e{};
  e.key = sim_->makeKey(t_ns, phase, source_);
  e.kind = Simulation::Kind::kTimer;
  e.ref = id;
  sim_->push(std::move(e));
  return id;
}

TimerId EngineContext::schedulePeriodic(std::uint64_t rate_num, std::uint64_t rate_den,
                                        TimeNs offset_ns, Phase phase, TimerHandler handler) {
  PeriodicGrid grid(rate_num, rate_den, offset_ns);
  const TimerId id = sim_->timers_.size();
  const std::int64_t k = grid.firstIndexAtOrAfter(sim_->now_);
  const TimeNs t = grid.time(k);
  sim_->timers_.push_back({std::move(handler), source_, phase, true, false, grid});
  Simulation::Event e{};
  e.key = sim_->makeKey(t, phase, source_);
  e.kind = Simulation::Kind::kPeriodic;
  e.ref = id;
  e.k = k;
  sim_->push(std::move(e));
  return id;
}

void EngineContext::cancel(TimerId id) {
  if (id < sim_->timers_.size()) sim_->timers_[id].cancelled = true;
}

void EngineContext::publish(std::string_view topic, std::shared_ptr<const ProtoMessage> msg,
                            TimeNs latency_ns) {
  if (latency_ns < 0) throw std::logic_error(name() + ": negative publish latency");
  const std::uint32_t id = sim_->topicId(topic);
  auto& t = sim_->topics_[id];
  const std::string& type = msg->GetDescriptor()->full_name();
  if (t.type.empty()) {
    t.type = type;
  } else if (t.type != type) {
    throw std::logic_error(name() + " published " + type + " on topic '" + t.name +
                           "', which carries " + t.type);
  }
  // One delivery event per subscriber, in subscription order; each is ordered by the
  // publisher's source and sequence, so subscribers see a deterministic order.
  for (std::size_t i = 0; i < t.subs.size(); ++i) {
    Simulation::Event e{};
    e.key = sim_->makeKey(sim_->now_ + latency_ns + t.subs[i].latency_ns, Phase::kDeliver,
                          source_);
    e.kind = Simulation::Kind::kDelivery;
    e.ref = i;
    e.topic = id;
    e.env = Envelope{id, source_, sim_->now_, msg};
    sim_->push(std::move(e));
  }
}

void EngineContext::reportMetric(std::string_view metric, double value) {
  if (!sim_->record_) return;
  auto* m = sim_->record_->add_metric();
  m->set_name(name() + "." + std::string(metric));
  m->set_value(value);
}

void EngineContext::endTrial() { sim_->end_requested_ = true; }

// ---------------------------------------------------------------------------------------
// Simulation

Simulation::Simulation(SimulationConfig config) : config_(config) {
  contexts_.push_back(std::unique_ptr<EngineContext>(new EngineContext(this, 0)));
}
Simulation::~Simulation() = default;

Component& Simulation::add(std::unique_ptr<Component> component) {
  if (assembled_) throw std::logic_error("Simulation::add after assemble()");
  if (find(component->name())) {
    throw std::invalid_argument("duplicate component name '" + component->name() + "'");
  }
  const auto source = static_cast<std::uint32_t>(components_.size() + 1);
  if (auto* cm = dynamic_cast<ContinuousModel*>(component.get())) {
    continuous_.push_back(cm);
    continuous_source_.push_back(source);
  }
  components_.push_back(std::move(component));
  contexts_.push_back(std::unique_ptr<EngineContext>(new EngineContext(this, source)));
  return *components_.back();
}

void Simulation::assemble() {
  if (assembled_) return;
  for (std::size_t i = 0; i < components_.size(); ++i) {
    Wiring w(this, static_cast<std::uint32_t>(i + 1));
    components_[i]->declare(w);
  }
  assembled_ = true;
}

Component* Simulation::find(std::string_view name) const {
  for (auto& c : components_) {
    if (c->name() == name) return c.get();
  }
  return nullptr;
}

std::uint32_t Simulation::topicId(std::string_view name) {
  auto it = topic_index_.find(std::string(name));
  if (it != topic_index_.end()) return it->second;
  const auto id = static_cast<std::uint32_t>(topics_.size());
  topics_.push_back({std::string(name), {}, {}});
  topic_index_.emplace(std::string(name), id);
  return id;
}

EventKey Simulation::makeKey(TimeNs t, Phase phase, std::uint32_t source) {
  EventKey k;
  k.time = t;
  k.phase = phase;
  k.source = source;
  k.seq = seq_[source]++;
  k.microstep = 0;
  if (in_instant_ && t == now_) {
    // Scheduled during this instant for this instant: it keeps the current microstep
    // only if it sorts after the event being handled; otherwise it is the next microstep.
    k.microstep = current_.microstep;
    if (!(current_ < k)) k.microstep = current_.microstep + 1;
  }
  return k;
}

void Simulation::push(Event e) {
  heap_.push_back(std::move(e));
  std::push_heap(heap_.begin(), heap_.end(), EventCompare{});
}

void Simulation::hashEvent(const Event& e) {
  // Little-endian fixed-width fields, exactly as Sha256::updateU64 would write them.
  hashU64(static_cast<std::uint64_t>(e.key.time));
  hashU64((static_cast<std::uint64_t>(e.key.microstep) << 8) |
          static_cast<std::uint64_t>(e.key.phase));
  hashU64(e.key.source);
  hashU64(e.key.seq);
  hashU64(static_cast<std::uint64_t>(e.kind));
  switch (e.kind) {
    case Kind::kPeriodic: hashU64(static_cast<std::uint64_t>(e.k)); break;
    case Kind::kDelivery: {
      hashU64(e.topic);
      const std::size_t n = e.env.payload->ByteSizeLong();
      hashU64(n);
      // proto2 scalars only: the bytes are deterministic.
      if (hash_len_ + n > kHashBuf) flushHash();
      if (n <= kHashBuf) {
        e.env.payload->SerializeWithCachedSizesToArray(hash_buf_ + hash_len_);
        hash_len_ += n;
      } else {
        std::string big;
        e.env.payload->SerializeToString(&big);
        hasher_.update(big);
      }
      break;
    }
    case Kind::kStateEvent: {
      std::uint64_t bits;
      std::memcpy(&bits, &e.adv.t_event_s, 8);
      hashU64(bits);
      hashU64(e.adv.event_id);
      flushHash();
      continuous_[e.ref]->hashState(hasher_);
      break;
    }
    case Kind::kTimer: break;
  }
  if (hash_len_ >= kHashBuf - 64) flushHash();
  ++events_;
  if (record_ && config_.checkpoint_every_events > 0 &&
      events_ % config_.checkpoint_every_events == 0) {
    flushHash();
    const auto d = hasher_.peek();
    record_->add_checkpoint_hash(std::string(reinterpret_cast<const char*>(d.data()), 8));
  }
}

void Simulation::zeno(TimeNs t) {
  std::map<std::uint32_t, std::uint32_t> counts;
  for (auto s : instant_sources_) ++counts[s];
  std::ostringstream os;
  os << "Zeno: more than " << config_.max_events_per_instant << " events at t = " << t
     << " ns in trial " << trial_ << "; sources:";
  for (auto& [s, n] : counts) {
    os << " " << (s == 0 ? std::string("engine") : components_[s - 1]->name()) << " (" << n
       << ")";
  }
  throw ZenoError(os.str());
}

void Simulation::handle(Event& e) {
  EngineContext& ctx = *contexts_[e.key.source];
  // Wall time of the handler, only when asked for (never part of the simulation's state).
  const auto wall_start =
      handler_timer_ ? std::chrono::steady_clock::now() : std::chrono::steady_clock::time_point{};
  std::uint32_t ran = e.key.source;
  switch (e.kind) {
    case Kind::kTimer: {
      Timer& tm = timers_[e.ref];
      if (tm.cancelled) return;
      hashEvent(e);
      tm.cancelled = true;  // one-shot
      ran = tm.source;
      tm.handler(*contexts_[tm.source]);
      break;
    }
    case Kind::kPeriodic: {
      if (timers_[e.ref].cancelled) return;
      hashEvent(e);
      // Schedule the next tick from its index before running the handler, so a handler
      // that cancels its own source takes effect on that next tick.
      Event next{};
      next.kind = Kind::kPeriodic;
      next.ref = e.ref;
      next.k = e.k + 1;
      const TimeNs t_next = timers_[e.ref].grid.time(next.k);
      next.key = makeKey(t_next, timers_[e.ref].phase, timers_[e.ref].source);
      push(std::move(next));
      Timer& tm = timers_[e.ref];
      ran = tm.source;
      tm.handler(*contexts_[tm.source]);
      break;
    }
    case Kind::kDelivery: {
      hashEvent(e);
      ++stats_.deliveries;
      const Subscription& sub = topics_[e.topic].subs[e.ref];
      ran = sub.subscriber;
      sub.handler(*contexts_[sub.subscriber], e.env);
      break;
    }
    case Kind::kStateEvent: {
      hashEvent(e);
      ++stats_.state_events;
      continuous_[e.ref]->onStateEvent(ctx, e.adv);
      break;
    }
  }
  static constexpr std::string_view kNames[] = {"timer", "periodic", "delivery", "state"};
  if (handler_timer_) {
    const auto wall = std::chrono::steady_clock::now() - wall_start;
    handler_timer_(ran, kNames[static_cast<int>(e.kind)],
                   std::chrono::duration_cast<std::chrono::nanoseconds>(wall).count());
  }
  if (observer_) observer_(e.key, kNames[static_cast<int>(e.kind)]);
}

TrialStats Simulation::runTrial(std::uint32_t index, proto::TrialRecord& record,
                                const std::string& phase, bool learning) {
  if (!assembled_) assemble();
  // Per-trial reset: empty queue, fresh timers, sequences, RNG streams and hash.
  heap_.clear();
  timers_.clear();
  seq_.assign(components_.size() + 1, 0);
  for (auto& c : contexts_) c->streams_.clear();
  now_ = 0;
  current_ = EventKey{};
  in_instant_ = false;
  trial_ = index;
  phase_ = phase;
  learning_ = learning;
  end_requested_ = false;
  hasher_ = Sha256();
  hash_len_ = 0;
  events_ = 0;
  stats_ = TrialStats{};
  record_ = &record;
  record.set_index(index);
  record.set_phase(phase);

  hasher_.update(std::string_view("ttsim-trial-v1"));
  hasher_.updateU64(config_.seed);
  hasher_.updateU64(index);
  hasher_.updateU64(phase.size());
  hasher_.update(phase);
  hasher_.updateU64(learning ? 1 : 0);

  for (std::size_t i = 0; i < components_.size(); ++i) {
    components_[i]->onTrialStart(*contexts_[i + 1]);
  }

  const TimeNs timeout = config_.trial_timeout_ns;
  while (!end_requested_) {
    TimeNs T = heap_.empty() ? timeout : std::min(heap_.front().key.time, timeout);
    // Advance continuous models in declaration order; state events lower the frontier.
    std::uint32_t stuck = 0;
    for (std::size_t m = 0; m < continuous_.size(); ++m) {
      for (;;) {
        const Advance a = continuous_[m]->advanceTo(T);
        if (!a.state_event) break;
        TimeNs te = std::max(ceilToNs(a.t_event_s), now_);
        if (++stuck > config_.max_events_per_instant) {
          instant_sources_.assign(stuck, continuous_source_[m]);
          zeno(te);
        }
        Event e{};
        e.kind = Kind::kStateEvent;
        e.ref = m;
        e.adv = a;
        e.key = makeKey(te, Phase::kPhysics, continuous_source_[m]);
        push(std::move(e));
        T = std::min(T, te);
      }
    }
    if (T >= timeout && (heap_.empty() || heap_.front().key.time >= timeout)) {
      now_ = timeout;
      stats_.timed_out = true;
      break;
    }
    now_ = T;
    // Handle the instant.
    in_instant_ = true;
    instant_events_ = 0;
    instant_sources_.clear();
    while (!heap_.empty() && heap_.front().key.time == T) {
      std::pop_heap(heap_.begin(), heap_.end(), EventCompare{});
      Event e = std::move(heap_.back());
      heap_.pop_back();
      current_ = e.key;
      if (++instant_events_ > config_.max_events_per_instant) zeno(T);
      instant_sources_.push_back(e.key.source);
      handle(e);
    }
    in_instant_ = false;
  }

  stats_.end_time_ns = now_;
  stats_.events = events_;
  for (std::size_t i = 0; i < components_.size(); ++i) {
    components_[i]->onTrialEnd(*contexts_[i + 1], record);
  }
  record.set_sim_time_s(nsToSeconds(now_));
  record.set_event_count(events_);
  // The record's own content (without the digest) closes the trial's hash.
  std::string bytes;
  record.clear_digest();
  record.SerializeToString(&bytes);
  flushHash();
  hasher_.update(bytes);
  const auto d = hasher_.finish();
  record.set_digest(std::string(reinterpret_cast<const char*>(d.data()), d.size()));
  record_ = nullptr;
  return stats_;
}

}  // namespace ttsim
