/* A small external plugin, written in C to prove the ABI is plain C. It counts timer ticks
 * and received messages, draws from its RNG stream, echoes every message it receives on
 * "ext/echo" after 1 ms, and keeps a cross-trial trial counter as its saved state. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "engine/plugin_abi.h"

typedef struct {
  const ttsim_host_api* host;
  unsigned rate_hz;
  unsigned long long ticks, messages, trials, bytes;
  double rng_sum;
} Counter;

static void* create(const ttsim_host_api* host, const char* config, size_t len, char* err,
                    size_t err_len) {
  char buf[64] = {0};
  unsigned rate = 100;
  if (len >= sizeof buf) len = sizeof buf - 1;
  memcpy(buf, config, len);
  if (len > 0 && sscanf(buf, "rate_hz=%u", &rate) != 1) {
    snprintf(err, err_len, "config '%s': expected rate_hz=N", buf);
    return NULL;
  }
  if (rate == 0) {
    snprintf(err, err_len, "rate_hz must be positive");
    return NULL;
  }
  Counter* c = (Counter*)calloc(1, sizeof(Counter));
  c->host = host;
  c->rate_hz = rate;
  return c;
}

static void destroy(void* self) { free(self); }

static void on_trial_start(void* self) {
  Counter* c = (Counter*)self;
  c->ticks = c->messages = c->bytes = 0;
  c->rng_sum = 0;
  c->host->schedule_periodic(c->host->host, c->rate_hz, 1, 0, TTSIM_PHASE_DECIDE, 1);
}

static void on_timer(void* self, uint64_t tag) {
  Counter* c = (Counter*)self;
  if (tag == 1) {
    ++c->ticks;
    c->rng_sum += c->host->rng_uniform(c->host->host, "jitter");
  }
}

static void on_message(void* self, const char* topic, const char* type, const void* bytes,
                       size_t len) {
  Counter* c = (Counter*)self;
  (void)topic;
  ++c->messages;
  c->bytes += len;
  c->host->publish(c->host->host, "ext/echo", type, bytes, len, 1000000);
}

static void on_trial_end(void* self) {
  Counter* c = (Counter*)self;
  ++c->trials;
  c->host->report_metric(c->host->host, "ticks", (double)c->ticks);
  c->host->report_metric(c->host->host, "messages", (double)c->messages);
  c->host->report_metric(c->host->host, "rng_sum", c->rng_sum);
  c->host->report_metric(c->host->host, "trials_so_far", (double)c->trials);
}

static size_t save_state(void* self, void* buf, size_t cap) {
  Counter* c = (Counter*)self;
  if (cap >= sizeof c->trials) memcpy(buf, &c->trials, sizeof c->trials);
  return sizeof c->trials;
}

static int load_state(void* self, const void* buf, size_t len) {
  Counter* c = (Counter*)self;
  if (len != sizeof c->trials) return -1;
  memcpy(&c->trials, buf, len);
  return 0;
}

static const ttsim_plugin_api kApi = {
    TTSIM_PLUGIN_ABI_VERSION, "test.counter", create, destroy, on_trial_start, on_timer,
    on_message, on_trial_end, save_state, load_state};

#ifdef TTSIM_TEST_WRONG_ABI
static const ttsim_plugin_api kWrong = {
    TTSIM_PLUGIN_ABI_VERSION + 1, "test.wrong", create, destroy, on_trial_start, on_timer,
    on_message, on_trial_end, save_state, load_state};
const ttsim_plugin_api* ttsim_plugin_entry(uint32_t v) {
  (void)v;
  return &kWrong;
}
#else
const ttsim_plugin_api* ttsim_plugin_entry(uint32_t host_abi_version) {
  return host_abi_version == TTSIM_PLUGIN_ABI_VERSION ? &kApi : NULL;
}
#endif
