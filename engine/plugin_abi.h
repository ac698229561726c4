/* The C entry point of external ttsim plugins (shared libraries).
 *
 * A plugin library exports
 *     const ttsim_plugin_api* ttsim_plugin_entry(uint32_t host_abi_version);
 * The host passes its ABI version; the plugin returns its function table (whose
 * abi_version must equal the host's) or NULL if it cannot serve that version.
 *
 * A plugin sees the engine only through ttsim_host_api: time, RNG, timers, messages and
 * metrics. Messages cross the boundary as serialized protobuf (type name + bytes). All
 * callbacks run on the simulation thread; a plugin must not keep global mutable state,
 * read the wall clock or start threads that touch simulation state.
 */
#ifndef TTSIM_PLUGIN_ABI_H_
#define TTSIM_PLUGIN_ABI_H_

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define TTSIM_PLUGIN_ABI_VERSION 1u

/* Phases (engine/event.h). */
enum {
  TTSIM_PHASE_PHYSICS = 0,
  TTSIM_PHASE_SENSE = 1,
  TTSIM_PHASE_DELIVER = 2,
  TTSIM_PHASE_DECIDE = 3,
  TTSIM_PHASE_ACTUATE = 4,
  TTSIM_PHASE_RECORD = 5
};

typedef struct ttsim_host_api {
  uint32_t abi_version;
  void* host; /* pass back as the first argument of every call */
  int64_t (*now_ns)(void* host);
  uint32_t (*trial)(void* host);
  /* Draws from the stream (seed, plugin instance name, purpose, trial). */
  uint64_t (*rng_u64)(void* host, const char* purpose);
  double (*rng_uniform)(void* host, const char* purpose);
  double (*rng_normal)(void* host, const char* purpose);
  /* Timers call on_timer(self, tag). Return an id for cancel, or 0 on error. */
  uint64_t (*schedule_at)(void* host, int64_t t_ns, uint32_t phase, uint64_t tag);
  uint64_t (*schedule_periodic)(void* host, uint64_t rate_num, uint64_t rate_den,
                                int64_t offset_ns, uint32_t phase, uint64_t tag);
  void (*cancel)(void* host, uint64_t id);
  /* Publish serialized protobuf `type_name` on `topic`. Returns 0 on success. */
  int (*publish)(void* host, const char* topic, const char* type_name, const void* bytes,
                 size_t len, int64_t latency_ns);
  void (*report_metric)(void* host, const char* name, double value);
} ttsim_host_api;

typedef struct ttsim_plugin_api {
  uint32_t abi_version;
  const char* type_name;
  /* Create an instance. On failure return NULL and write a message into err. */
  void* (*create)(const ttsim_host_api* host, const char* config, size_t config_len, char* err,
                  size_t err_len);
  void (*destroy)(void* self);
  void (*on_trial_start)(void* self);
  void (*on_timer)(void* self, uint64_t tag);
  void (*on_message)(void* self, const char* topic, const char* type_name, const void* bytes,
                     size_t len);
  void (*on_trial_end)(void* self);
  /* Cross-trial state: write up to cap bytes into buf, return the full size needed. */
  size_t (*save_state)(void* self, void* buf, size_t cap);
  /* Return 0 on success. */
  int (*load_state)(void* self, const void* buf, size_t len);
} ttsim_plugin_api;

typedef const ttsim_plugin_api* (*ttsim_plugin_entry_fn)(uint32_t host_abi_version);

#ifdef __cplusplus
}
#endif

#endif /* TTSIM_PLUGIN_ABI_H_ */
