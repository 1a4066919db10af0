// DDS helpers shared by every process (docs/design.md "DDS"): topic names, the QoS
// of each topic, and a participant built from the cluster settings.
//
// QoS decisions (docs/design.md "DDS" says why):
// - Resource limits: every topic sets max_instances, max_samples and
//   max_samples_per_instance to 0 ("unlimited" in 2.9.1; the defaults allow only
//   10 instances, and LENGTH_UNLIMITED breaks keyed writes); histories are
//   bounded by KEEP_LAST depths instead.
// - tasks and results: unkeyed, RELIABLE, VOLATILE, KEEP_LAST. An unkeyed
//   KEEP_LAST history is bounded by its depth whatever happens, so a long run
//   cannot grow writer memory (keyed per-task instances leak in 2.9.1; see
//   docs/design.md "DDS"). Depths
//   are far above what is ever unacknowledged at once (the dispatcher keeps at
//   most the advertised free slots in flight); a sample evicted unacknowledged
//   would only cost a deadline re-dispatch. (run_id, task_id, attempt) in the
//   payload identifies a sample; the coordinator deduplicates.
// - workers and progress: RELIABLE + TRANSIENT_LOCAL, KEEP_LAST depth 1, so a
//   late joiner sees the current state of every worker / run at once. A worker
//   disposes its instance on a clean exit. Keyed by worker_key / run_key, the
//   FNV-1a 128 of the id (status_key()): a 16-byte key is its own key hash, so
//   any vendor's reader can tell which instance a dispose is about.
// - Writers repair lost samples on a 100 ms heartbeat (default 3 s stalled batches).
// - Endpoints announce no XTypes TypeInformation (docs/design.md "DDS": other
//   vendors, Cyclone DDS 0.10 at least, reject 2.9.1's encoding of it and drop
//   the endpoint); matching is by type name.
// - Built-in loopback transports use a 16 MiB SHM segment (default 512 KiB holds
//   only ~19 results and bursts stalled delivery); deploy/fastdds/loopback.xml too.
#pragma once

#include <array>
#include <atomic>
#include <map>
#include <mutex>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/ContentFilteredTopic.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <privflock_idl/status.h>

namespace privflock::dds {

namespace fdds = eprosima::fastdds::dds;

inline constexpr const char* kTasksTopic = "privflock/tasks";        // idl::FlightTasks
inline constexpr const char* kResultsTopic = "privflock/results";    // idl::FlightResults
inline constexpr const char* kWorkersTopic = "privflock/workers";    // idl::WorkerStatus
inline constexpr const char* kProgressTopic = "privflock/progress";  // idl::RunProgress

enum class TopicKind { tasks, results, workers, progress };

inline constexpr int kTaskWriterDepth = 1024;    // tasks (~2 KB each) the coordinator keeps for repairs
inline constexpr int kResultWriterDepth = 256;   // results (~26 KB each) a worker keeps for repairs
inline constexpr int kStreamReaderDepth = 1024;  // tasks / results a reader buffers before take()

// QoS of a writer / reader on `kind`'s topic, starting from the entity's
// default QoS (so an XML default profile applies), then the settings above.
fdds::DataWriterQos writer_qos(TopicKind kind, const fdds::Publisher& publisher);
fdds::DataReaderQos reader_qos(TopicKind kind, const fdds::Subscriber& subscriber);

// The domain to join: `cli_domain` when given, else the FLOCK_DOMAIN environment
// variable, else `config_domain`. Throws std::invalid_argument for a value
// outside [0, 232] or a FLOCK_DOMAIN that is not an integer.
int resolve_domain(std::optional<int> cli_domain, int config_domain);

// Unicast discovery on the built-in loopback transports (ParticipantSettings::local_peers).
// A participant's id is its place among the DDS processes of a host (0, 1, ...,
// in start order); ports 7410 + 250 d + 2 id. Coordinators and monitors announce
// to ids 0..119, so they find every process of a host that holds up to 120
// (they answer, and the others learn of them that way); workers announce to
// ids 0..3 only, where a coordinator that spawned them (it starts first) or a
// monitor usually sits: workers need not discover each other.
inline constexpr std::uint32_t kObserverLocalPeers = 120;
inline constexpr std::uint32_t kWorkerLocalPeers = 4;
inline constexpr std::uint32_t kShmSegmentBytes = 16u << 20;  // coordinators, monitors

// How to build a participant.
struct ParticipantSettings {
  int domain = 73;         // DDS domain id, [0, 232]
  std::string profile;     // Fast DDS XML profiles file; its default participant profile applies.
                           // "" = FASTRTPS_DEFAULT_PROFILES_FILE if set, else the built-in
                           // loopback-only transports (SHM + UDPv4 on 127.0.0.1)
  double lease_s = 3.0;    // participant lease (s); announcements every lease_s / 3
  std::string name;        // participant name, shown by DDS tools
  std::string security;    // DDS Security: a node folder of deploy/security/make-pki.sh ("" = none);
                           // checked first (common/dds_security.hpp), SecurityError when bad
  // Built-in loopback transports only (profile ""): unicast discovery announces
  // to participant ids 0..local_peers-1 of this host (docs/design.md "DDS":
  // how many processes one host holds). Workers use kWorkerLocalPeers, so that
  // discovery traffic grows with the pool, not with its square.
  std::uint32_t local_peers = kObserverLocalPeers;
  // Built-in loopback transports only: this participant's shared-memory segment
  // (bytes), which holds the samples it sends until every local reader took them.
  std::uint32_t shm_segment_bytes = kShmSegmentBytes;
};

// A worker with `slots` slots: the SHM segment for its results (at most
// slots + prefetch in flight, 26 KB each for 9 robots, 290 KB for 100), 2-16 MiB.
std::uint32_t worker_shm_segment_bytes(int slots);

// Loads a Fast DDS XML profiles file once per process (a second call for the
// same file, or for the file FASTRTPS_DEFAULT_PROFILES_FILE names, does
// nothing). Throws std::runtime_error naming the file when it cannot be loaded.
void load_profiles_file(const std::string& path);

// A domain participant with one publisher and one subscriber; owns every
// entity created through it and deletes them all on destruction.
// Not thread-safe for creation calls; the entities themselves are.
//
// It starts disabled: nothing is announced and nothing is discovered until
// enable(). Create the readers and writers first, then enable(). (In 2.9.1 a
// remote endpoint announced while local endpoints were still being created
// sometimes never matched one of them — seen: a coordinator that never saw a
// worker's result writer, with every SEDP message on the wire acknowledged.
// Endpoints that exist before the participant announces itself avoid that
// window.) Writes on a disabled participant's writers fail.
class Participant {
 public:
  // Throws SecurityError (common/dds_security.hpp) when settings.security's
  // files are bad or cannot be combined with the profile's discovery, and
  // std::runtime_error when the profile or the participant fails.
  // `listener` gets the discovery callbacks (on_participant_discovery ...)
  // only: its status mask is empty, so every reader and writer keeps its own
  // listener's callbacks.
  explicit Participant(const ParticipantSettings& settings,
                       fdds::DomainParticipantListener* listener = nullptr);
  ~Participant();
  Participant(const Participant&) = delete;
  Participant& operator=(const Participant&) = delete;

  // Starts discovery (idempotent, thread-safe). Throws std::runtime_error when
  // Fast DDS refuses, and SecurityError naming the topics when the node's
  // permissions do not allow one of its readers or writers.
  void enable();
  bool enabled() const { return enabled_.load(); }

  fdds::DomainParticipant& participant() { return *participant_; }
  fdds::Publisher& publisher() { return *publisher_; }
  fdds::Subscriber& subscriber() { return *subscriber_; }
  int domain() const { return domain_; }

  // The topic `name` of `type` (registered on first use), created once.
  // Registers the IDL TypeObjects first, so content filters work. Its
  // endpoints announce no TypeInformation (Cyclone DDS 0.10 rejects 2.9.1's).
  fdds::Topic& topic(const std::string& name, fdds::TypeSupport type);
  // A content-filtered view of `base` (created once per `name`), with the
  // built-in SQL filter or the filter class `filter_class`. Throws
  // std::runtime_error when the filter is rejected.
  fdds::ContentFilteredTopic& filtered_topic(const std::string& name, fdds::Topic& base,
                                             const std::string& expression,
                                             const std::vector<std::string>& parameters,
                                             const char* filter_class = nullptr);
  // The tasks topic as worker `worker_id` reads it: only tasks assigned to it
  // (common/task_filter.hpp). Throws std::invalid_argument for an id with a quote.
  fdds::ContentFilteredTopic& worker_tasks_topic(const std::string& worker_id);

  // Typed shorthands for the four privflock topics.
  fdds::Topic& tasks_topic();
  fdds::Topic& results_topic();
  fdds::Topic& workers_topic();
  fdds::Topic& progress_topic();

 private:
  int domain_ = 0;
  std::string security_;  // the node's security folder ("" = plain)
  std::atomic<bool> enabled_{false};
  std::mutex enable_mutex_;
  fdds::DomainParticipant* participant_ = nullptr;  // owned (factory-allocated)
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::Topic*> topics_;
  std::map<std::string, fdds::ContentFilteredTopic*> filtered_;
};

// True when a Fast DDS call succeeded.
inline bool ok(const eprosima::fastrtps::types::ReturnCode_t& rc) {
  return rc() == static_cast<std::uint32_t>(eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
}

// A quoted DDS-SQL string parameter: 'text' (text must not hold a quote).
std::string sql_quote(const std::string& text);

// The instance key of a worker's status or a run's progress: the FNV-1a 128
// digest of the worker / run id, most significant byte first (idl/status.idl
// says why not the id itself).
using StatusKey = std::array<std::uint8_t, 16>;
StatusKey status_key(std::string_view id);
// A key as 32 lower-case hex digits.
std::string key_hex(const StatusKey& key);
// Set the key field from the id field; call before every write or dispose.
void set_key(idl::WorkerStatus& status);
void set_key(idl::RunProgress& progress);
// True when the sample's key field is its id's status_key().
bool key_matches(const idl::WorkerStatus& status);
bool key_matches(const idl::RunProgress& progress);

}  // namespace privflock::dds
