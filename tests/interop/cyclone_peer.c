/* cyclone_peer: an Eclipse Cyclone DDS (0.10, Debian) peer of a privflock
 * cluster, built only from idl/flight.idl and idl/status.idl with idlc, the
 * way another lab's tool would be (tests/interop/cyclone_interop.sh drives it):
 *
 *   cyclone_peer follow  --domain D --out FILE.jsonl
 *       reads every privflock topic (tasks, results, workers, progress) and
 *       writes each sample it takes as one JSON line, every field (doubles with
 *       17 significant digits, so they read back exactly; NaN as null; the
 *       observations as their count and FNV-1a 64 digest), disposes and
 *       unregistrations as their key; until SIGTERM / SIGINT.
 *   cyclone_peer bridge  --coordinator-domain A --worker-domain B --name ID [--progress-readers N]
 *       a DDS bridge: on domain A it is worker ID (status, tasks, results), on
 *       domain B the coordinator of the real flock-workers there. Tasks for ID
 *       go to B addressed to the worker whose status it relays, results and
 *       status (and the status's dispose) come back renamed ID, and run
 *       progress is relayed from A to B. Every relayed sample is read and
 *       written by Cyclone. Until SIGTERM / SIGINT.
 *       --progress-readers N: relay no worker status (so the coordinator on A
 *       sees no worker and sends nothing) until the progress writer on B has
 *       matched N readers, so monitors there see the run from its start.
 *   cyclone_peer publish --domain D --worker ID --run ID [--seconds S] [--bad-key]
 *       publishes one WorkerStatus and one RunProgress (distinct values in
 *       every field, printed as JSON lines on stdout) every 100 ms for S
 *       seconds, then disposes both and waits for acknowledgements.
 *       --bad-key: the status's worker_key is not its id's (readers must ignore it).
 *
 * Exit 0, 1 on a DDS error, 2 on a usage error. Keys: worker_key / run_key are
 * FNV-1a 64 of the id (idl/status.idl); the peer checks every key it reads and
 * reports a wrong one in the sample's "key_ok" field. */
#include <inttypes.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "dds/dds.h"
#include "flight.h"
#include "status.h"

static volatile sig_atomic_t g_stop = 0;
static void on_signal(int sig) {
  (void)sig;
  g_stop = 1;
}

static void die(const char *what, dds_return_t rc) {
  fprintf(stderr, "cyclone_peer: %s: %s\n", what, dds_strretcode(rc < 0 ? -rc : rc));
  exit(1);
}

static dds_entity_t check(dds_entity_t e, const char *what) {
  if (e < 0) die(what, e);
  return e;
}

static uint64_t fnv1a64(const void *data, size_t n, uint64_t h) {
  const unsigned char *p = data;
  for (size_t i = 0; i < n; i++) {
    h ^= p[i];
    h *= 0x100000001b3ull;
  }
  return h;
}
static const uint64_t kFnvOffset = 0xcbf29ce484222325ull;

/* The instance key of a status / progress sample: FNV-1a 128 of the id, most
 * significant byte first (idl/status.idl). */
static void key_of(const char *id, uint8_t key[16]) {
  typedef unsigned __int128 u128;
  const u128 prime = ((u128)1 << 88) | 0x13b;
  u128 h = ((u128)0x6c62272e07bb0142ull << 64) | 0x62b821756295c58dull;
  for (const unsigned char *p = (const unsigned char *)id; *p; p++) {
    h ^= *p;
    h *= prime;
  }
  for (int i = 0; i < 16; i++) key[i] = (uint8_t)(h >> (120 - 8 * i));
}
static bool key_is(const uint8_t key[16], const char *id) {
  uint8_t want[16];
  key_of(id, want);
  return memcmp(key, want, 16) == 0;
}
static const char *key_hex(const uint8_t key[16], char out[33]) {
  for (int i = 0; i < 16; i++) snprintf(out + 2 * i, 3, "%02x", key[i]);
  return out;
}

/* ---- JSON output ---- */

typedef struct {
  FILE *f;
  bool first;
} json_t;

static void j_begin(json_t *j, FILE *f) {
  j->f = f;
  j->first = true;
  fputc('{', f);
}
static void j_key(json_t *j, const char *k) {
  fprintf(j->f, "%s\"%s\":", j->first ? "" : ",", k);
  j->first = false;
}
static void j_str_value(FILE *f, const char *s) {
  fputc('"', f);
  for (const unsigned char *p = (const unsigned char *)(s ? s : ""); *p; p++) {
    if (*p == '"' || *p == '\\') fprintf(f, "\\%c", *p);
    else if (*p < 0x20) fprintf(f, "\\u%04x", *p);
    else fputc(*p, f);
  }
  fputc('"', f);
}
static void j_double_value(FILE *f, double v) {
  if (isnan(v)) fputs("null", f);
  else if (isinf(v)) fputs(v > 0 ? "1e999" : "-1e999", f); /* Python's json reads these as +-inf */
  else fprintf(f, "%.17g", v);
}
static void j_str(json_t *j, const char *k, const char *v) {
  j_key(j, k);
  j_str_value(j->f, v);
}
static void j_u64(json_t *j, const char *k, uint64_t v) {
  j_key(j, k);
  fprintf(j->f, "%" PRIu64, v);
}
static void j_i64(json_t *j, const char *k, int64_t v) {
  j_key(j, k);
  fprintf(j->f, "%" PRId64, v);
}
static void j_bool(json_t *j, const char *k, bool v) {
  j_key(j, k);
  fputs(v ? "true" : "false", j->f);
}
static void j_double(json_t *j, const char *k, double v) {
  j_key(j, k);
  j_double_value(j->f, v);
}
static void j_doubles(json_t *j, const char *k, const dds_sequence_double *s) {
  j_key(j, k);
  fputc('[', j->f);
  for (uint32_t i = 0; i < s->_length; i++) {
    if (i) fputc(',', j->f);
    j_double_value(j->f, s->_buffer[i]);
  }
  fputc(']', j->f);
}
static void j_key16(json_t *j, const char *k, const uint8_t key[16]) {
  char hex[33];
  j_str(j, k, key_hex(key, hex));
}
static void j_end(json_t *j) {
  fputs("}\n", j->f);
  fflush(j->f);
}

static const char *instance_state_name(dds_instance_state_t s) {
  switch (s) {
    case DDS_IST_ALIVE: return "alive";
    case DDS_IST_NOT_ALIVE_DISPOSED: return "disposed";
    case DDS_IST_NOT_ALIVE_NO_WRITERS: return "no_writers";
  }
  return "unknown";
}

static void j_head(json_t *j, FILE *f, const char *topic, const dds_sample_info_t *info) {
  j_begin(j, f);
  j_str(j, "topic", topic);
  j_bool(j, "valid", info->valid_data);
  j_str(j, "instance_state", instance_state_name(info->instance_state));
}

static void print_task(FILE *f, const privflock_idl_FlightTask *t, const dds_sample_info_t *info) {
  json_t j;
  j_head(&j, f, "tasks", info);
  j_str(&j, "run_id", t->run_id);
  j_u64(&j, "task_id", t->task_id);
  j_str(&j, "worker_id", t->worker_id);
  j_u64(&j, "attempt", t->attempt);
  j_u64(&j, "generation", t->generation);
  j_u64(&j, "index", t->index);
  j_str(&j, "flight_json", t->spec.flight_json);
  j_double(&j, "observation_hz", t->spec.observation_hz);
  j_u64(&j, "seed", t->spec.seed);
  j_doubles(&j, "genes", &t->spec.genes);
  j_i64(&j, "leader_id", t->spec.leader_id);
  j_end(&j);
}

static void print_result(FILE *f, const privflock_idl_FlightResult *r, const dds_sample_info_t *info) {
  json_t j;
  j_head(&j, f, "results", info);
  j_str(&j, "run_id", r->run_id);
  j_u64(&j, "task_id", r->task_id);
  j_u64(&j, "attempt", r->attempt);
  j_str(&j, "worker_id", r->worker_id);
  j_u64(&j, "status", (uint64_t)r->status);
  j_str(&j, "error", r->error);
  j_i64(&j, "leader_id", r->leader_id);
  j_doubles(&j, "stats", &r->stats);
  j_u64(&j, "robots", r->robots);
  j_u64(&j, "observation_samples", r->observation_samples);
  j_u64(&j, "observations_count", r->observations._length);
  j_u64(&j, "observations_fnv1a64",
        fnv1a64(r->observations._buffer, r->observations._length * sizeof(float), kFnvOffset));
  j_double(&j, "wall_time_s", r->wall_time_s);
  j_end(&j);
}

static void print_status(FILE *f, const privflock_idl_WorkerStatus *s, const dds_sample_info_t *info) {
  json_t j;
  j_head(&j, f, "workers", info);
  j_key16(&j, "worker_key", s->worker_key);
  if (!info->valid_data) { /* a dispose / unregistration: only the key is known */
    j_end(&j);
    return;
  }
  j_bool(&j, "key_ok", key_is(s->worker_key, s->worker_id));
  j_str(&j, "worker_id", s->worker_id);
  j_str(&j, "host", s->host);
  j_u64(&j, "pid", s->pid);
  j_str(&j, "version", s->version);
  j_u64(&j, "slots", s->slots);
  j_u64(&j, "busy", s->busy);
  j_u64(&j, "free_slots", s->free_slots);
  j_u64(&j, "flights_done", s->flights_done);
  j_u64(&j, "flights_failed", s->flights_failed);
  j_double(&j, "flights_per_s", s->flights_per_s);
  j_u64(&j, "state", (uint64_t)s->state);
  j_u64(&j, "sequence_number", s->sequence_number);
  j_u64(&j, "prefetch", s->prefetch);
  j_u64(&j, "accepting", s->accepting);
  j_str(&j, "build_id", s->build_id);
  j_end(&j);
}

static void print_progress(FILE *f, const privflock_idl_RunProgress *p, const dds_sample_info_t *info) {
  json_t j;
  j_head(&j, f, "progress", info);
  j_key16(&j, "run_key", p->run_key);
  if (!info->valid_data) {
    j_end(&j);
    return;
  }
  j_bool(&j, "key_ok", key_is(p->run_key, p->run_id));
  j_str(&j, "run_id", p->run_id);
  j_str(&j, "experiment_name", p->experiment_name);
  j_u64(&j, "phase", (uint64_t)p->phase);
  j_u64(&j, "generation", p->generation);
  j_u64(&j, "generations_total", p->generations_total);
  j_u64(&j, "batch_done", p->batch_done);
  j_u64(&j, "batch_total", p->batch_total);
  j_u64(&j, "flights_done", p->flights_done);
  j_u64(&j, "flights_total", p->flights_total);
  j_u64(&j, "flights_failed", p->flights_failed);
  j_double(&j, "flights_per_s", p->flights_per_s);
  j_double(&j, "best_flocking_loss", p->best_flocking_loss);
  j_double(&j, "best_genetic_loss", p->best_genetic_loss);
  j_double(&j, "best_privacy_loss", p->best_privacy_loss);
  j_double(&j, "discriminator_loss", p->discriminator_loss);
  j_double(&j, "discriminator_accuracy", p->discriminator_accuracy);
  j_double(&j, "eta_s", p->eta_s);
  j_str(&j, "coordinator_host", p->coordinator_host);
  j_doubles(&j, "best_flocking_history", &p->best_flocking_history);
  j_doubles(&j, "best_genetic_history", &p->best_genetic_history);
  j_double(&j, "discriminator_held_out_accuracy", p->discriminator_held_out_accuracy);
  j_end(&j);
}

/* ---- Topics and QoS (common/dds.hpp has the cluster's) ---- */

enum kind { TASKS, RESULTS, WORKERS, PROGRESS, KINDS };
static const char *const kTopicNames[KINDS] = {"privflock/tasks", "privflock/results", "privflock/workers",
                                               "privflock/progress"};
static const dds_topic_descriptor_t *const kDescriptors[KINDS] = {
    &privflock_idl_FlightTasks_desc, &privflock_idl_FlightResults_desc, &privflock_idl_WorkerStatus_desc,
    &privflock_idl_RunProgress_desc};
static const size_t kSampleSizes[KINDS] = {sizeof(privflock_idl_FlightTasks), sizeof(privflock_idl_FlightResults),
                                           sizeof(privflock_idl_WorkerStatus), sizeof(privflock_idl_RunProgress)};

typedef struct {
  dds_entity_t participant;
  dds_entity_t topics[KINDS];
} peer_t;

static void peer_init(peer_t *p, int domain) {
  p->participant = check(dds_create_participant((dds_domainid_t)domain, NULL, NULL), "create participant");
  for (int k = 0; k < KINDS; k++)
    p->topics[k] = check(dds_create_topic(p->participant, kDescriptors[k], kTopicNames[k], NULL, NULL), kTopicNames[k]);
}

static bool is_state(enum kind k) { return k == WORKERS || k == PROGRESS; }

/* Readers: RELIABLE, KEEP_ALL (take everything, drop nothing), TRANSIENT_LOCAL
 * on the state topics so the current state arrives at once. */
static dds_entity_t make_reader(const peer_t *p, enum kind k) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  dds_qset_history(q, DDS_HISTORY_KEEP_ALL, 0);
  dds_qset_durability(q, is_state(k) ? DDS_DURABILITY_TRANSIENT_LOCAL : DDS_DURABILITY_VOLATILE);
  dds_entity_t r = check(dds_create_reader(p->participant, p->topics[k], q, NULL), "create reader");
  dds_delete_qos(q);
  return r;
}

/* Writers: as the cluster's (RELIABLE; state topics TRANSIENT_LOCAL KEEP_LAST 1),
 * XCDR1 (plain CDR, what Fast DDS 2.9.1 reads and writes; Cyclone's default for final types). */
static dds_entity_t make_writer(const peer_t *p, enum kind k) {
  dds_qos_t *q = dds_create_qos();
  dds_qset_reliability(q, DDS_RELIABILITY_RELIABLE, DDS_SECS(1));
  if (is_state(k)) {
    dds_qset_durability(q, DDS_DURABILITY_TRANSIENT_LOCAL);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1);
  } else {
    dds_qset_durability(q, DDS_DURABILITY_VOLATILE);
    dds_qset_history(q, DDS_HISTORY_KEEP_LAST, 1024);
  }
  dds_data_representation_id_t xcdr1 = DDS_DATA_REPRESENTATION_XCDR1;
  dds_qset_data_representation(q, 1, &xcdr1);
  dds_entity_t w = check(dds_create_writer(p->participant, p->topics[k], q, NULL), "create writer");
  dds_delete_qos(q);
  return w;
}

/* Takes one sample of kind k into `sample` (zeroed, owned by the caller, to be
 * released with release()). Returns false when there is none. */
static bool take_one(dds_entity_t reader, enum kind k, void *sample, dds_sample_info_t *info) {
  memset(sample, 0, kSampleSizes[k]);
  void *ptrs[1] = {sample};
  dds_return_t n = dds_take(reader, ptrs, info, 1, 1);
  if (n < 0) die("take", n);
  return n == 1;
}
static void release(enum kind k, void *sample) { dds_sample_free(sample, kDescriptors[k], DDS_FREE_CONTENTS); }

typedef union {
  privflock_idl_FlightTasks tasks;
  privflock_idl_FlightResults results;
  privflock_idl_WorkerStatus status;
  privflock_idl_RunProgress progress;
} any_sample_t;

static void wait_a_little(dds_entity_t waitset) {
  dds_return_t rc = dds_waitset_wait(waitset, NULL, 0, DDS_MSECS(100));
  if (rc < 0) die("waitset wait", rc);
}

static dds_entity_t waitset_on(dds_entity_t owner) { return check(dds_create_waitset(owner), "create waitset"); }
static void watch(dds_entity_t waitset, dds_entity_t reader) {
  dds_entity_t cond = check(dds_create_readcondition(reader, DDS_ANY_STATE), "create read condition");
  dds_return_t rc = dds_waitset_attach(waitset, cond, reader);
  if (rc < 0) die("waitset attach", rc);
}

/* ---- follow ---- */

static int follow(int domain, const char *out_path) {
  FILE *out = fopen(out_path, "w");
  if (!out) {
    fprintf(stderr, "cyclone_peer: cannot write --out %s\n", out_path);
    return 2;
  }
  peer_t p;
  peer_init(&p, domain);
  dds_entity_t readers[KINDS];
  dds_entity_t ws = waitset_on(p.participant);
  for (int k = 0; k < KINDS; k++) {
    readers[k] = make_reader(&p, (enum kind)k);
    watch(ws, readers[k]);
  }
  fprintf(stderr, "cyclone_peer: following domain %d\n", domain);
  uint64_t counts[KINDS] = {0};
  uint32_t task_writers = 0;
  while (!g_stop) {
    wait_a_little(ws);
    // Tasks are a volatile stream: a test starts sending them only once this
    // reader has matched the coordinator's writer (it waits for this line).
    dds_subscription_matched_status_t tm;
    if (dds_get_subscription_matched_status(readers[TASKS], &tm) == DDS_RETCODE_OK && tm.total_count > task_writers) {
      task_writers = tm.total_count;
      fprintf(stderr, "cyclone_peer: tasks reader matched %" PRIu32 " writer(s)\n", task_writers);
    }
    for (int k = 0; k < KINDS; k++) {
      any_sample_t s;
      dds_sample_info_t info;
      while (take_one(readers[k], (enum kind)k, &s, &info)) {
        counts[k]++;
        switch (k) {
          case TASKS: /* a line per task of the sample */
            if (info.valid_data)
              for (uint32_t i = 0; i < s.tasks.tasks._length; i++) print_task(out, &s.tasks.tasks._buffer[i], &info);
            break;
          case RESULTS: /* a line per result of the sample */
            if (info.valid_data)
              for (uint32_t i = 0; i < s.results.results._length; i++)
                print_result(out, &s.results.results._buffer[i], &info);
            break;
          case WORKERS: print_status(out, &s.status, &info); break;
          case PROGRESS: print_progress(out, &s.progress, &info); break;
        }
        release((enum kind)k, &s);
      }
    }
  }
  json_t j;
  j_begin(&j, out);
  j_str(&j, "topic", "summary");
  for (int k = 0; k < KINDS; k++) {
    dds_subscription_matched_status_t m;
    dds_get_subscription_matched_status(readers[k], &m);
    char name[64];
    snprintf(name, sizeof name, "%s_samples", kTopicNames[k] + strlen("privflock/"));
    j_u64(&j, name, counts[k]);
    snprintf(name, sizeof name, "%s_writers_matched_total", kTopicNames[k] + strlen("privflock/"));
    j_u64(&j, name, m.total_count);
  }
  j_end(&j);
  fclose(out);
  dds_delete(p.participant);
  return 0;
}

/* ---- bridge ---- */

/* Writes `sample` with its id field `*id_field` (a worker_id) replaced by `id`. */
static void write_renamed(dds_entity_t writer, void *sample, char **id_field, const char *id, const char *what) {
  char *saved = *id_field;
  *id_field = (char *)id;
  dds_return_t rc = dds_write(writer, sample);
  *id_field = saved;
  if (rc < 0) die(what, rc);
}

/* As write_renamed, for a sample of several elements: `id` replaces the
   sample's worker_id and that of each of its `n` elements, whose worker_id
   fields are `stride` bytes apart from `first`. */
static void write_renamed_all(dds_entity_t writer, void *sample, char **id_field, char **first, size_t stride,
                              uint32_t n, const char *id, const char *what) {
  char **saved = n ? malloc(n * sizeof *saved) : NULL;
  if (n && !saved) die("out of memory", DDS_RETCODE_OUT_OF_RESOURCES);
  for (uint32_t i = 0; i < n; i++) {
    char **f = (char **)((char *)first + i * stride);
    saved[i] = *f;
    *f = (char *)id;
  }
  write_renamed(writer, sample, id_field, id, what);
  for (uint32_t i = 0; i < n; i++) *(char **)((char *)first + i * stride) = saved[i];
  free(saved);
}

static int bridge(int domain_a, int domain_b, const char *name, int progress_readers) {
  peer_t a, b;
  peer_init(&a, domain_a);
  peer_init(&b, domain_b);
  /* Domain A: the bridge is worker `name`. Domain B: it is the coordinator. */
  const dds_entity_t a_tasks = make_reader(&a, TASKS), a_results = make_writer(&a, RESULTS);
  const dds_entity_t a_status = make_writer(&a, WORKERS), a_progress = make_reader(&a, PROGRESS);
  const dds_entity_t b_tasks = make_writer(&b, TASKS), b_results = make_reader(&b, RESULTS);
  const dds_entity_t b_status = make_reader(&b, WORKERS), b_progress = make_writer(&b, PROGRESS);
  const dds_entity_t ws = waitset_on(DDS_CYCLONEDDS_HANDLE);
  watch(ws, a_tasks);
  watch(ws, a_progress);
  watch(ws, b_results);
  watch(ws, b_status);
  uint8_t own_key[16], real_key[16] = {0};
  key_of(name, own_key);
  char real_id[256] = ""; /* the worker on B whose status we relay */
  char hex[33];
  uint64_t n_tasks = 0, n_results = 0, n_status = 0, n_progress = 0;
  fprintf(stderr, "cyclone_peer: bridging worker '%s' on domain %d to the workers of domain %d\n", name, domain_a,
          domain_b);
  /* Progress is TRANSIENT_LOCAL depth 1: a reader on B matched late sees only the latest sample. */
  while (!g_stop && progress_readers > 0) {
    dds_publication_matched_status_t pm;
    if (dds_get_publication_matched_status(b_progress, &pm) == DDS_RETCODE_OK &&
        pm.current_count >= (uint32_t)progress_readers) {
      fprintf(stderr, "cyclone_peer: progress writer on domain %d matched %" PRIu32 " reader(s); relaying\n", domain_b,
              pm.current_count);
      break;
    }
    dds_sleepfor(DDS_MSECS(20));
  }
  while (!g_stop) {
    wait_a_little(ws);
    any_sample_t s;
    dds_sample_info_t info;
    while (take_one(b_status, WORKERS, &s, &info)) {
      privflock_idl_WorkerStatus *st = &s.status;
      if (info.valid_data) {
        if (!key_is(st->worker_key, st->worker_id)) {
          fprintf(stderr, "cyclone_peer: status of '%s' with a wrong key ignored\n", st->worker_id);
        } else if (real_id[0] == '\0' || strcmp(real_id, st->worker_id) == 0) {
          if (real_id[0] == '\0') {
            snprintf(real_id, sizeof real_id, "%s", st->worker_id);
            memcpy(real_key, st->worker_key, 16);
            fprintf(stderr, "cyclone_peer: relaying worker '%s' (key %s) as '%s'\n", real_id, key_hex(real_key, hex),
                    name);
          }
          memcpy(st->worker_key, own_key, 16);
          write_renamed(a_status, st, &st->worker_id, name, "write status");
          n_status++;
        }
      } else if (info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED && real_id[0] &&
                 memcmp(st->worker_key, real_key, 16) == 0) {
        /* Fast DDS sent only the key hash: it is the key itself (idl/status.idl). */
        fprintf(stderr, "cyclone_peer: worker '%s' disposed its status (key %s); disposing '%s'\n", real_id,
                key_hex(st->worker_key, hex), name);
        privflock_idl_WorkerStatus key;
        memset(&key, 0, sizeof key);
        memcpy(key.worker_key, own_key, 16);
        key.worker_id = (char *)name;
        key.host = key.version = key.build_id = "";
        dds_return_t rc = dds_dispose(a_status, &key);
        if (rc < 0) die("dispose status", rc);
      }
      release(WORKERS, &s);
    }
    while (take_one(a_tasks, TASKS, &s, &info)) {
      privflock_idl_FlightTasks *t = &s.tasks;
      if (info.valid_data && strcmp(t->worker_id, name) == 0) {
        if (!real_id[0]) {
          fprintf(stderr, "cyclone_peer: %" PRIu32 " task(s) before any worker status on domain %d: dropped\n",
                  t->tasks._length, domain_b);
        } else if (t->tasks._length > 0) {
          write_renamed_all(b_tasks, t, &t->worker_id, &t->tasks._buffer[0].worker_id, sizeof t->tasks._buffer[0],
                            t->tasks._length, real_id, "write tasks");
          n_tasks += t->tasks._length;
        }
      }
      release(TASKS, &s);
    }
    while (take_one(b_results, RESULTS, &s, &info)) {
      privflock_idl_FlightResults *r = &s.results;
      if (info.valid_data && real_id[0] && strcmp(r->worker_id, real_id) == 0 && r->results._length > 0) {
        write_renamed_all(a_results, r, &r->worker_id, &r->results._buffer[0].worker_id, sizeof r->results._buffer[0],
                          r->results._length, name, "write results");
        n_results += r->results._length;
      }
      release(RESULTS, &s);
    }
    while (take_one(a_progress, PROGRESS, &s, &info)) {
      if (info.valid_data) {
        dds_return_t rc = dds_write(b_progress, &s.progress);
        if (rc < 0) die("write progress", rc);
        n_progress++;
      } else if (info.instance_state == DDS_IST_NOT_ALIVE_DISPOSED) {
        dds_return_t rc = dds_dispose(b_progress, &s.progress);
        if (rc < 0) die("dispose progress", rc);
      }
      release(PROGRESS, &s);
    }
  }
  /* Let the last relayed samples reach their readers. */
  dds_wait_for_acks(a_results, DDS_SECS(3));
  dds_wait_for_acks(a_status, DDS_SECS(3));
  dds_wait_for_acks(b_progress, DDS_SECS(3));
  fprintf(stderr,
          "cyclone_peer: relayed %" PRIu64 " tasks, %" PRIu64 " results, %" PRIu64 " statuses, %" PRIu64
          " progress samples\n",
          n_tasks, n_results, n_status, n_progress);
  dds_delete(a.participant);
  dds_delete(b.participant);
  return 0;
}

/* ---- publish ---- */

static int publish(int domain, const char *worker, const char *run, double seconds, bool bad_key) {
  peer_t p;
  peer_init(&p, domain);
  const dds_entity_t w_status = make_writer(&p, WORKERS), w_progress = make_writer(&p, PROGRESS);
  double f_hist[3] = {2.5, 1.25, 0.625}, y_hist[3] = {1.5, 0.75, -0.375};
  privflock_idl_RunProgress r;
  memset(&r, 0, sizeof r);
  r.run_id = (char *)run;
  key_of(run, r.run_key);
  r.experiment_name = "cyclone-experiment";
  r.phase = privflock_idl_PHASE_EVOLVING;
  r.generation = 3;
  r.generations_total = 7;
  r.batch_done = 4;
  r.batch_total = 9;
  r.flights_done = 31;
  r.flights_total = 72;
  r.flights_failed = 2;
  r.flights_per_s = 1.75;
  r.best_flocking_loss = 0.625;
  r.best_genetic_loss = -0.375;
  r.best_privacy_loss = 0.4375;
  r.discriminator_loss = 1.0625;
  r.discriminator_accuracy = 0.59375;
  r.eta_s = 123.5;
  r.coordinator_host = "cyclone-host";
  r.best_flocking_history._length = r.best_flocking_history._maximum = 3;
  r.best_flocking_history._buffer = f_hist;
  r.best_genetic_history._length = r.best_genetic_history._maximum = 3;
  r.best_genetic_history._buffer = y_hist;
  r.discriminator_held_out_accuracy = 0.34375;
  privflock_idl_WorkerStatus s;
  memset(&s, 0, sizeof s);
  s.worker_id = (char *)worker;
  key_of(worker, s.worker_key);
  if (bad_key) s.worker_key[15] ^= 1;
  s.host = "cyclone-host";
  s.pid = 4242;
  s.version = "9.8.7";
  s.slots = 3;
  s.busy = 1;
  s.free_slots = 2;
  s.flights_done = 17;
  s.flights_failed = 1;
  s.flights_per_s = 0.8125;
  s.state = privflock_idl_WORKER_BUSY;
  s.prefetch = 2;
  s.accepting = 4;
  s.build_id = "9.8.7+cyclonepeer/any/cc";
  const int rounds = (int)(seconds * 10.0 + 0.5);
  for (int i = 0; i < rounds && !g_stop; i++) {
    s.sequence_number = (uint64_t)i + 1;
    dds_return_t rc = dds_write(w_status, &s);
    if (rc < 0) die("write status", rc);
    rc = dds_write(w_progress, &r);
    if (rc < 0) die("write progress", rc);
    if (i == 0) {
      dds_sample_info_t info = {.valid_data = true, .instance_state = DDS_IST_ALIVE};
      print_status(stdout, &s, &info);
      print_progress(stdout, &r, &info);
    }
    dds_sleepfor(DDS_MSECS(100));
  }
  dds_return_t rc = dds_dispose(w_status, &s);
  if (rc < 0) die("dispose status", rc);
  rc = dds_dispose(w_progress, &r);
  if (rc < 0) die("dispose progress", rc);
  dds_wait_for_acks(w_status, DDS_SECS(3));
  dds_wait_for_acks(w_progress, DDS_SECS(3));
  fprintf(stderr, "cyclone_peer: published and disposed worker '%s' and run '%s'\n", worker, run);
  dds_delete(p.participant);
  return 0;
}

/* ---- command line ---- */

static void usage(const char *fmt, ...) {
  va_list ap;
  va_start(ap, fmt);
  fputs("cyclone_peer: ", stderr);
  vfprintf(stderr, fmt, ap);
  va_end(ap);
  fputs("\nusage: cyclone_peer follow --domain D --out FILE.jsonl\n"
        "       cyclone_peer bridge --coordinator-domain A --worker-domain B --name ID [--progress-readers N]\n"
        "       cyclone_peer publish --domain D --worker ID --run ID [--seconds S] [--bad-key]\n",
        stderr);
  exit(2);
}

static int domain_arg(const char *flag, const char *v) {
  char *end = NULL;
  long d = strtol(v, &end, 10);
  if (!*v || *end || d < 0 || d > 232) usage("%s must be a DDS domain id in [0, 232], got '%s'", flag, v);
  return (int)d;
}

int main(int argc, char **argv) {
  if (argc < 2) usage("no command");
  const char *cmd = argv[1];
  int domain = -1, domain_a = -1, domain_b = -1;
  const char *out = NULL, *name = NULL, *worker = NULL, *run = NULL;
  double seconds = 3.0;
  bool bad_key = false;
  int progress_readers = 0;
  for (int i = 2; i < argc; i++) {
    const char *a = argv[i];
    if (strcmp(a, "--bad-key") == 0) {
      bad_key = true;
      continue;
    }
    if (i + 1 >= argc) usage("%s needs a value", a);
    const char *v = argv[++i];
    if (strcmp(a, "--domain") == 0) domain = domain_arg(a, v);
    else if (strcmp(a, "--coordinator-domain") == 0) domain_a = domain_arg(a, v);
    else if (strcmp(a, "--worker-domain") == 0) domain_b = domain_arg(a, v);
    else if (strcmp(a, "--out") == 0) out = v;
    else if (strcmp(a, "--name") == 0) name = v;
    else if (strcmp(a, "--worker") == 0) worker = v;
    else if (strcmp(a, "--run") == 0) run = v;
    else if (strcmp(a, "--progress-readers") == 0) {
      char *end = NULL;
      long n = strtol(v, &end, 10);
      if (!*v || *end || n < 0 || n > 1000) usage("--progress-readers must be in [0, 1000], got '%s'", v);
      progress_readers = (int)n;
    }
    else if (strcmp(a, "--seconds") == 0) {
      char *end = NULL;
      seconds = strtod(v, &end);
      if (!*v || *end || !(seconds > 0 && seconds < 3600)) usage("--seconds must be in (0, 3600), got '%s'", v);
    } else usage("unknown option %s", a);
  }
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  if (strcmp(cmd, "follow") == 0) {
    if (domain < 0 || !out) usage("follow needs --domain and --out");
    return follow(domain, out);
  }
  if (strcmp(cmd, "bridge") == 0) {
    if (domain_a < 0 || domain_b < 0 || !name) usage("bridge needs --coordinator-domain, --worker-domain and --name");
    if (domain_a == domain_b) usage("--coordinator-domain and --worker-domain must differ");
    return bridge(domain_a, domain_b, name, progress_readers);
  }
  if (strcmp(cmd, "publish") == 0) {
    if (domain < 0 || !worker || !run) usage("publish needs --domain, --worker and --run");
    return publish(domain, worker, run, seconds, bad_key);
  }
  usage("unknown command '%s'", cmd);
  return 2;
}
