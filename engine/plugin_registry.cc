#include "engine/plugin_registry.h"

#include <dlfcn.h>
#include <google/protobuf/descriptor.h>
#include <google/protobuf/dynamic_message.h>

#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/plugin_abi.h"
#include "engine/sha256.h"

namespace ttsim {

void PluginRegistry::add(const std::string& type, std::string description,
                         PluginFactory factory) {
  if (!entries_.emplace(type, Entry{std::move(description), std::move(factory)}).second) {
    throw std::logic_error("plugin type '" + type + "' registered twice");
  }
}

std::vector<std::pair<std::string, std::string>> PluginRegistry::list() const {
  std::vector<std::pair<std::string, std::string>> out;
  for (auto& [k, e] : entries_) out.emplace_back(k, e.description);
  return out;
}

std::unique_ptr<Component> PluginRegistry::create(const PluginArgs& args) const {
  if (args.spec.has_library()) {
    std::string path = args.spec.library();
    if (!path.empty() && path[0] != '/' && !args.scenario_dir.empty()) {
      path = args.scenario_dir + "/" + path;
    }
    return loadExternalPlugin(path, args.spec);
  }
  auto it = entries_.find(args.spec.type());
  if (it == entries_.end()) {
    throw std::runtime_error("plugin '" + args.spec.name() + "': unknown type '" +
                             args.spec.type() + "'");
  }
  return it->second.factory(args);
}

std::string fileSha256(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return Sha256::hex(Sha256::of(ss.str()));
}

namespace {

// A plugin behind the C ABI. The host API's `host` pointer is this adapter; it holds the
// engine context of the callback in progress, so the plugin can only act while the engine
// is calling it.
class ExternalPlugin final : public Component {
 public:
  ExternalPlugin(const proto::PluginSpec& spec, void* dl, const ttsim_plugin_api* api)
      : Component(spec.name()), spec_(spec), dl_(dl), api_(api) {
    host_.abi_version = TTSIM_PLUGIN_ABI_VERSION;
    host_.host = this;
    host_.now_ns = [](void* h) -> int64_t { return self(h)->ctx().now(); };
    host_.trial = [](void* h) -> uint32_t { return self(h)->ctx().trial(); };
    host_.rng_u64 = [](void* h, const char* p) -> uint64_t { return self(h)->ctx().rng(p).nextU64(); };
    host_.rng_uniform = [](void* h, const char* p) { return self(h)->ctx().rng(p).uniform(); };
    host_.rng_normal = [](void* h, const char* p) { return self(h)->ctx().rng(p).normal(); };
    host_.schedule_at = [](void* h, int64_t t, uint32_t phase, uint64_t tag) -> uint64_t {
      auto* me = self(h);
      if (phase >= static_cast<uint32_t>(kPhaseCount) || t < me->ctx().now()) return 0;
      return 1 + me->ctx().scheduleAt(t, static_cast<Phase>(phase), [me, tag](EngineContext& c) {
        me->call(c, [&] { me->api_->on_timer(me->handle_, tag); });
      });
    };
    host_.schedule_periodic = [](void* h, uint64_t num, uint64_t den, int64_t off, uint32_t phase,
                                 uint64_t tag) -> uint64_t {
      auto* me = self(h);
      if (phase >= static_cast<uint32_t>(kPhaseCount) || num == 0 || den == 0) return 0;
      try {
        return 1 + me->ctx().schedulePeriodic(num, den, off, static_cast<Phase>(phase),
                                              [me, tag](EngineContext& c) {
                                                me->call(c, [&] { me->api_->on_timer(me->handle_, tag); });
                                              });
      } catch (const std::exception&) {
        return 0;
      }
    };
    host_.cancel = [](void* h, uint64_t id) {
      if (id > 0) self(h)->ctx().cancel(id - 1);
    };
    host_.publish = [](void* h, const char* topic, const char* type, const void* bytes, size_t len,
                       int64_t latency) -> int {
      auto* me = self(h);
      const auto* desc =
          google::protobuf::DescriptorPool::generated_pool()->FindMessageTypeByName(type);
      if (!desc || latency < 0) return -1;
      const auto* proto = google::protobuf::MessageFactory::generated_factory()->GetPrototype(desc);
      std::shared_ptr<ProtoMessage> msg(proto->New());
      if (!msg->ParseFromArray(bytes, static_cast<int>(len))) return -2;
      try {
        me->ctx().publish(topic, std::move(msg), latency);
      } catch (const std::exception&) {
        return -3;
      }
      return 0;
    };
    host_.report_metric = [](void* h, const char* n, double v) { self(h)->ctx().reportMetric(n, v); };

    char err[512] = {0};
    handle_ = api_->create(&host_, spec.config().data(), spec.config().size(), err, sizeof err);
    if (!handle_) {
      dlclose(dl_);
      throw std::runtime_error("plugin '" + spec.name() + "': create failed: " + err);
    }
  }

  ~ExternalPlugin() override {
    if (handle_) api_->destroy(handle_);
    dlclose(dl_);
  }

  void declare(Wiring& w) override {
    const TimeNs latency = spec_.has_latency_s() ? secondsToNs(spec_.latency_s()) : 0;
    for (const auto& topic : spec_.subscribe()) {
      w.subscribe(topic, latency, [this, topic](EngineContext& c, const Envelope& e) {
        std::string bytes;
        e.payload->SerializeToString(&bytes);
        const std::string& type = e.payload->GetDescriptor()->full_name();
        call(c, [&] {
          api_->on_message(handle_, topic.c_str(), type.c_str(), bytes.data(), bytes.size());
        });
      });
    }
  }
  void onTrialStart(EngineContext& c) override {
    call(c, [&] { api_->on_trial_start(handle_); });
  }
  void onTrialEnd(EngineContext& c, proto::TrialRecord&) override {
    call(c, [&] { api_->on_trial_end(handle_); });
  }
  std::string saveState() const override {
    const size_t n = api_->save_state(handle_, nullptr, 0);
    std::string s(n, '\0');
    if (n) api_->save_state(handle_, s.data(), n);
    return s;
  }
  void loadState(const std::string& bytes) override {
    if (api_->load_state(handle_, bytes.data(), bytes.size()) != 0) {
      throw std::runtime_error("plugin '" + name() + "' rejected its saved state");
    }
  }

 private:
  static ExternalPlugin* self(void* h) { return static_cast<ExternalPlugin*>(h); }
  EngineContext& ctx() {
    if (!ctx_) throw std::logic_error("plugin '" + name() + "' called the host outside a callback");
    return *ctx_;
  }
  template <class F>
  void call(EngineContext& c, F&& f) {
    EngineContext* prev = ctx_;
    ctx_ = &c;
    f();
    ctx_ = prev;
  }

  proto::PluginSpec spec_;
  void* dl_;
  const ttsim_plugin_api* api_;
  ttsim_host_api host_{};
  void* handle_ = nullptr;
  EngineContext* ctx_ = nullptr;
};

}  // namespace

std::unique_ptr<Component> loadExternalPlugin(const std::string& path,
                                              const proto::PluginSpec& spec) {
  void* dl = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!dl) {
    throw std::runtime_error("plugin '" + spec.name() + "': cannot load " + path + ": " + dlerror());
  }
  auto entry = reinterpret_cast<ttsim_plugin_entry_fn>(dlsym(dl, "ttsim_plugin_entry"));
  if (!entry) {
    dlclose(dl);
    throw std::runtime_error("plugin '" + spec.name() + "': " + path +
                             " does not export ttsim_plugin_entry");
  }
  const ttsim_plugin_api* api = entry(TTSIM_PLUGIN_ABI_VERSION);
  if (!api || api->abi_version != TTSIM_PLUGIN_ABI_VERSION) {
    // Read the table before dlclose: it lives in the library.
    const std::string theirs = api ? std::to_string(api->abi_version) : std::string("none");
    dlclose(dl);
    throw std::runtime_error("plugin '" + spec.name() + "': " + path + " speaks ABI version " +
                             theirs + ", this ttsim speaks " +
                             std::to_string(TTSIM_PLUGIN_ABI_VERSION));
  }
  return std::make_unique<ExternalPlugin>(spec, dl, api);
}

}  // namespace ttsim
