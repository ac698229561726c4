// The co-simulation master: components, the event queue, typed messages, one trial's loop.
//
// Theory of operation (DESIGN.md "Engine rules"):
//   loop:
//     T ← time of the next queued event (or the trial timeout)
//     for each continuous model, in declaration order:
//        advance it to T; a model may stop early at a state event at exact time t*,
//        which is queued at tick ceil(t*) (phase kPhysics) and lowers T for the models
//        after it. A model ahead of T (a lookahead model such as the arm, whose inputs only
//        change at its own control ticks) is left where it is.
//     handle every event at T in EventKey order, including events scheduled for T while
//     handling (superdense microsteps, capped: a longer cascade is a ZenoError).
//
// Components get time, randomness, scheduling and messages only from their EngineContext.
#pragma once

#include <google/protobuf/message.h>

#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <unordered_map>
#include <vector>

#include "engine/event.h"
#include "engine/rng.h"
#include "engine/sha256.h"
#include "engine/time.h"
#include "log.pb.h"

namespace ttsim {

class Simulation;
class EngineContext;

using ProtoMessage = google::protobuf::Message;

/// A message in flight or being delivered.
struct Envelope {
  std::uint32_t topic = 0;
  std::uint32_t publisher = 0;   ///< source index of the publisher
  TimeNs sent_ns = 0;
  std::shared_ptr<const ProtoMessage> payload;
};

using MessageHandler = std::function<void(EngineContext&, const Envelope&)>;
using TimerHandler = std::function<void(EngineContext&)>;

/// Handle of a scheduled timer or periodic source, for cancel().
using TimerId = std::uint64_t;

/// A cascade of same-instant events past the cap, or a continuous model stuck at one time.
class ZenoError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Wiring declared once, when the simulation is assembled: subscriptions.
class Wiring {
 public:
  /// Subscribe to `topic`; deliveries arrive `latency_ns` after publication (plus the
  /// publisher's own latency), in phase kDeliver.
  void subscribe(std::string_view topic, TimeNs latency_ns, MessageHandler handler);

  /// Typed subscription: the handler receives the payload as `M`.
  template <class M>
  void subscribe(std::string_view topic, TimeNs latency_ns,
                 std::function<void(EngineContext&, const M&)> handler) {
    declareType(topic, M::descriptor()->full_name());
    subscribe(topic, latency_ns, [h = std::move(handler)](EngineContext& ctx, const Envelope& e) {
      h(ctx, static_cast<const M&>(*e.payload));
    });
  }
  /// Fix a topic's payload type; publishing another type to it is a logic error.
  void declareType(std::string_view topic, const std::string& full_type_name);

 private:
  friend class Simulation;
  Wiring(Simulation* sim, std::uint32_t source) : sim_(sim), source_(source) {}
  Simulation* sim_;
  std::uint32_t source_;
};

/// Anything that takes part in a simulation: world models, sensors, agents, loggers.
/// Immutable configuration is fixed at construction; everything that changes is either
/// per-trial (rebuilt in onTrialStart) or cross-trial state returned by saveState().
class Component {
 public:
  explicit Component(std::string name) : name_(std::move(name)) {}
  virtual ~Component() = default;
  Component(const Component&) = delete;
  Component& operator=(const Component&) = delete;

  const std::string& name() const { return name_; }

  /// Called once at assembly: declare subscriptions.
  virtual void declare(Wiring& wiring) { (void)wiring; }
  /// Start of a trial at time 0: reset per-trial state, schedule timers and periodic sources.
  virtual void onTrialStart(EngineContext& ctx) { (void)ctx; }
  /// End of a trial: contribute to the trial record.
  virtual void onTrialEnd(EngineContext& ctx, proto::TrialRecord& record) {
    (void)ctx;
    (void)record;
  }
  /// Cross-trial state (learned parameters, counters) for trial-boundary snapshots.
  virtual std::string saveState() const { return {}; }
  /// @throws std::runtime_error if the bytes are not a state this component wrote.
  virtual void loadState(const std::string& bytes) { (void)bytes; }
  /// Replay only: the record this trial produced when it was recorded, given before the
  /// trial runs again. A component whose inputs came from outside the simulation (the
  /// hardware bridge's robot samples) takes them from here instead.
  virtual void prepareReplay(const proto::TrialRecord& recorded) { (void)recorded; }

 private:
  std::string name_;
};

/// The result of advancing a continuous model.
struct Advance {
  bool state_event = false;   ///< stopped early at a state event
  double t_event_s = 0.0;     ///< its exact time
  std::uint32_t event_id = 0; ///< model-specific kind, passed back to onStateEvent
};

/// A model with continuous state, integrated between events.
class ContinuousModel : public Component {
 public:
  using Component::Component;
  /// Advance from the model's current time to `frontier_ns` (no-op if already there or
  /// beyond), or stop at the first state event on the way: apply its reset (bounce, snap
  /// onto the surface) and return its exact time. Must not publish or schedule; that is
  /// done in onStateEvent when the engine handles the event.
  virtual Advance advanceTo(TimeNs frontier_ns) = 0;
  /// The engine handles a state event returned by advanceTo (at tick ceil(t_event_s)).
  virtual void onStateEvent(EngineContext& ctx, const Advance& event) {
    (void)ctx;
    (void)event;
  }
  /// Hash of the continuous state, folded into the digest at every state event.
  virtual void hashState(Sha256& h) const { (void)h; }
};

/// A component's view of the engine. One per component; valid during callbacks.
class EngineContext {
 public:
  TimeNs now() const;
  double nowSeconds() const { return nsToSeconds(now()); }
  std::uint32_t trial() const;
  std::uint64_t seed() const;
  /// The study phase of this trial and whether agents may learn in it.
  const std::string& studyPhase() const;
  bool learning() const;
  const std::string& name() const;
  std::uint32_t source() const { return source_; }

  /// The stream for (seed, this component's name, purpose, this trial).
  RngStream& rng(std::string_view purpose);

  /// One-shot timer at absolute time `t_ns` (>= now).
  /// @throws std::logic_error if t_ns is in the past.
  TimerId scheduleAt(TimeNs t_ns, Phase phase, TimerHandler handler);
  /// Periodic source: rate_num/rate_den Hz from offset_ns, k-th tick computed from k.
  TimerId schedulePeriodic(std::uint64_t rate_num, std::uint64_t rate_den, TimeNs offset_ns,
                           Phase phase, TimerHandler handler);
  void cancel(TimerId id);

  /// Publish on `topic` (declared by name); each subscriber receives it after
  /// latency_ns plus its subscription latency.
  void publish(std::string_view topic, std::shared_ptr<const ProtoMessage> msg,
               TimeNs latency_ns = 0);
  template <class M, class = std::enable_if_t<std::is_base_of_v<ProtoMessage, M>>>
  void publish(std::string_view topic, const M& msg, TimeNs latency_ns = 0) {
    publish(topic, std::make_shared<M>(msg), latency_ns);
  }

  /// Add a named metric to this trial's record.
  void reportMetric(std::string_view name, double value);
  /// Ask the engine to end the trial once the current instant is complete.
  void endTrial();

 private:
  friend class Simulation;
  EngineContext(Simulation* sim, std::uint32_t source) : sim_(sim), source_(source) {}
  Simulation* sim_;
  std::uint32_t source_;
  std::vector<std::pair<std::string, std::unique_ptr<RngStream>>> streams_;
};

struct SimulationConfig {
  std::uint64_t seed = 0;
  std::uint32_t max_events_per_instant = 1000;
  TimeNs trial_timeout_ns = 10 * kNsPerSecond;
  std::uint32_t checkpoint_every_events = 64;
};

/// Statistics of one trial's event loop.
struct TrialStats {
  std::uint64_t events = 0;
  std::uint64_t state_events = 0;
  std::uint64_t deliveries = 0;
  TimeNs end_time_ns = 0;
  bool timed_out = false;
};

class Simulation {
 public:
  explicit Simulation(SimulationConfig config);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  /// Add a component; its source index is its position (1-based; 0 is the engine).
  /// Continuous models are advanced in the order they are added.
  Component& add(std::unique_ptr<Component> component);
  template <class T>
  T& add(std::unique_ptr<T> c) {
    return static_cast<T&>(add(std::unique_ptr<Component>(std::move(c))));
  }
  /// Declare subscriptions. Call once after all components are added.
  void assemble();

  /// Run trial `index` from time 0 to its end; fills `record` (index, digest, events,
  /// sim time, metrics, and whatever components add).
  /// @throws ZenoError on a runaway same-instant cascade.
  TrialStats runTrial(std::uint32_t index, proto::TrialRecord& record,
                      const std::string& phase = "main", bool learning = false);

  const std::vector<std::unique_ptr<Component>>& components() const { return components_; }
  Component* find(std::string_view name) const;
  const SimulationConfig& config() const { return config_; }

  /// Optional observer of every handled event (tests, tracing). Called after the handler.
  using EventObserver = std::function<void(const EventKey&, std::string_view what)>;
  void setEventObserver(EventObserver obs) { observer_ = std::move(obs); }
  /// Optional wall-clock timer of every handler (hardware sessions' cycle budget): called
  /// after each handler with the index of the component whose code ran (0 = the engine,
  /// i = components()[i - 1]; for a delivery, the subscriber), the event kind and the
  /// handler's wall time in ns. Read-only: nothing it sees enters a digest or the record.
  using HandlerTimer =
      std::function<void(std::uint32_t component, std::string_view what, std::int64_t wall_ns)>;
  void setHandlerTimer(HandlerTimer timer) { handler_timer_ = std::move(timer); }

 private:
  friend class EngineContext;
  friend class Wiring;

  enum class Kind : std::uint8_t { kTimer, kPeriodic, kDelivery, kStateEvent };
  struct Subscription {
    std::uint32_t subscriber;
    TimeNs latency_ns;
    MessageHandler handler;
  };
  struct Topic {
    std::string name;
    std::string type;  // full protobuf type name, empty until declared
    std::vector<Subscription> subs;
  };
  struct Timer {
    TimerHandler handler;
    std::uint32_t source;
    Phase phase;
    bool periodic;
    bool cancelled;
    PeriodicGrid grid{1};
  };
  struct Event {
    EventKey key;
    Kind kind;
    std::uint64_t ref;      // timer id, or index into topic subs / model
    std::int64_t k;         // periodic index
    std::uint32_t topic;
    Envelope env;
    Advance adv;
  };
  struct EventCompare {
    bool operator()(const Event& a, const Event& b) const { return b.key < a.key; }
  };

  std::uint32_t topicId(std::string_view name);
  void push(Event e);
  EventKey makeKey(TimeNs t, Phase phase, std::uint32_t source);
  void handle(Event& e);
  void hashEvent(const Event& e);
  [[noreturn]] void zeno(TimeNs t);

  SimulationConfig config_;
  std::vector<std::unique_ptr<Component>> components_;
  std::vector<std::unique_ptr<EngineContext>> contexts_;  // [0] engine, [i] component i
  std::vector<ContinuousModel*> continuous_;
  std::vector<std::uint32_t> continuous_source_;
  std::vector<Topic> topics_;
  std::unordered_map<std::string, std::uint32_t> topic_index_;
  bool assembled_ = false;

  // Per-trial state.
  std::vector<Event> heap_;
  std::deque<Timer> timers_;   // deque: handlers may add timers while running
  std::vector<std::uint64_t> seq_;          // per source
  TimeNs now_ = 0;
  EventKey current_{};
  bool in_instant_ = false;
  std::uint32_t trial_ = 0;
  std::string phase_ = "main";
  bool learning_ = false;
  bool end_requested_ = false;
  std::uint32_t instant_events_ = 0;
  std::vector<std::uint32_t> instant_sources_;
  Sha256 hasher_;
  // Event bytes are batched in a fixed buffer before they reach SHA-256 (one EVP call per
  // ~4 KiB instead of several per event); flushed before every checkpoint hash, before a
  // model hashes its state, and at the end of the trial.
  static constexpr std::size_t kHashBuf = 4096;
  unsigned char hash_buf_[kHashBuf + 64];
  std::size_t hash_len_ = 0;
  void hashU64(std::uint64_t v) {
    for (int i = 0; i < 8; ++i) hash_buf_[hash_len_ + i] = static_cast<unsigned char>(v >> (8 * i));
    hash_len_ += 8;
  }
  void flushHash() {
    hasher_.update(hash_buf_, hash_len_);
    hash_len_ = 0;
  }
  std::uint64_t events_ = 0;
  proto::TrialRecord* record_ = nullptr;
  TrialStats stats_;
  EventObserver observer_;
  HandlerTimer handler_timer_;
};

}  // namespace ttsim
