#include "common/dds.hpp"

#include "common/dds_security.hpp"
#include "common/task_filter.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <mutex>
#include <set>
#include <stdexcept>

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/log/Log.hpp>
#include <fastdds/dds/log/StdoutErrConsumer.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <privflock_idl/flightPubSubTypes.h>
#include <privflock_idl/flightTypeObject.h>
#include <privflock_idl/statusPubSubTypes.h>
#include <privflock_idl/statusTypeObject.h>
#include <spdlog/spdlog.h>

namespace privflock::dds {

namespace {

void unlimited_limits(fdds::ResourceLimitsQosPolicy& limits) {
  // 0 = unlimited in 2.9.1 for all three (docs/design.md "DDS").
  limits.max_instances = 0;
  limits.max_samples = 0;
  limits.max_samples_per_instance = 0;
}

bool is_state_topic(TopicKind kind) { return kind == TopicKind::workers || kind == TopicKind::progress; }

std::string canonical_or_same(const std::string& path) {
  std::error_code ec;
  auto c = std::filesystem::weakly_canonical(path, ec);
  return ec ? path : c.string();
}

void register_type_objects() {
  static std::once_flag once;
  std::call_once(once, [] {
    ::registerflightTypes();
    ::registerstatusTypes();
  });
}

// Built-in loopback-only transports (ClusterConfig::profile == ""): SHM plus
// UDPv4 bound to 127.0.0.1, unicast discovery to 127.0.0.1.
void apply_loopback(fdds::DomainParticipantQos& qos, const ParticipantSettings& s) {
  using namespace eprosima::fastdds::rtps;
  using eprosima::fastrtps::rtps::IPLocator;
  using eprosima::fastrtps::rtps::Locator_t;
  auto udp = std::make_shared<UDPv4TransportDescriptor>();
  udp->interfaceWhiteList = {"127.0.0.1"};
  // An initial peer without a port reaches participant ids 0..range-1 on this
  // host (default 4): coordinators and monitors reach up to 120 processes,
  // workers only ids 0..3 (ParticipantSettings::local_peers).
  // Ids whose discovery port would pass 65535 on a high domain are left out.
  const int fitting_ids = (65535 - (7410 + 250 * s.domain)) / 2 + 1;
  udp->maxInitialPeersRange =
      static_cast<std::uint32_t>(std::clamp(static_cast<int>(s.local_peers), 1, std::max(1, fitting_ids)));
  auto shm = std::make_shared<SharedMemTransportDescriptor>();
  // The default 512 KiB segment holds only ~19 results of 26 KB: a burst from a
  // many-slot worker overflowed it and stalled delivery (bench_dds ingest).
  // Workers size theirs from their slots (worker_shm_segment_bytes).
  shm->segment_size(s.shm_segment_bytes);
  qos.transport().use_builtin_transports = false;
  qos.transport().user_transports.clear();
  qos.transport().user_transports.push_back(shm);
  qos.transport().user_transports.push_back(udp);
  auto& builtin = qos.wire_protocol().builtin;
  Locator_t local;
  IPLocator::setIPv4(local, 127, 0, 0, 1);
  builtin.metatrafficUnicastLocatorList.clear();
  builtin.metatrafficUnicastLocatorList.push_back(local);
  builtin.initialPeersList.clear();
  builtin.initialPeersList.push_back(local);
}

// The participant profile of an XML profiles file marked is_default_profile="true",
// else its first participant profile, else "".
std::string default_participant_profile(const std::string& path) {
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  static const std::regex tag(R"(<participant\b[^>]*>)");
  static const std::regex name(R"re(profile_name\s*=\s*"([^"]*)")re");
  static const std::regex is_default(R"re(is_default_profile\s*=\s*"true")re");
  std::string first;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), tag); it != std::sregex_iterator(); ++it) {
    const std::string t = it->str();
    std::smatch m;
    if (!std::regex_search(t, m, name)) continue;
    if (std::regex_search(t, is_default)) return m[1];
    if (first.empty()) first = m[1];
  }
  return first;
}

}  // namespace

namespace {

// The settings writers and readers of a topic share: RELIABLE, unlimited
// resource limits, KEEP_LAST; state topics TRANSIENT_LOCAL depth 1, streams
// VOLATILE with depth `stream_depth`.
template <class Qos>
void common_qos(Qos& q, TopicKind kind, int stream_depth) {
  q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  unlimited_limits(q.resource_limits());
  q.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  if (is_state_topic(kind)) {
    q.durability().kind = fdds::TRANSIENT_LOCAL_DURABILITY_QOS;
    q.history().depth = 1;
  } else {
    q.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
    q.history().depth = stream_depth;
    // A stream sample carries a variable number of tasks or results: the
    // generator sizes FlightResults at 100 results (203 KB) and the default
    // policy allocates that for every sample kept; payloads of their own size instead.
    q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  }
  q.resource_limits().allocated_samples = 16;
}

}  // namespace

std::uint32_t worker_shm_segment_bytes(int slots) {
  const std::uint64_t bytes = (2ull << 20) + static_cast<std::uint64_t>(std::max(0, slots)) * (1ull << 20);
  return static_cast<std::uint32_t>(std::min<std::uint64_t>(bytes, kShmSegmentBytes));
}

fdds::DataWriterQos writer_qos(TopicKind kind, const fdds::Publisher& publisher) {
  fdds::DataWriterQos q = publisher.get_default_datawriter_qos();
  common_qos(q, kind, kind == TopicKind::tasks ? kTaskWriterDepth : kResultWriterDepth);
  if (kind == TopicKind::tasks) {
    // Writer-side filtering for every worker: by default a writer keeps the
    // filters of at most 32 readers, and every reader beyond gets every task
    // and drops all but its own. No maximum here.
    q.writer_resource_limits().reader_filters_allocation =
        eprosima::fastrtps::ResourceLimitedContainerConfig::dynamic_allocation_configuration(8);
  }
  q.reliability().max_blocking_time = eprosima::fastrtps::Duration_t(1, 0);
  // A lost first transmission is repaired at the next heartbeat: 3 s by default,
  // which stalls a batch; 100 ms keeps repairs well under a flight's duration.
  q.reliable_writer_qos().times.heartbeatPeriod = eprosima::fastrtps::Duration_t(0, 100'000'000);
  return q;
}

fdds::DataReaderQos reader_qos(TopicKind kind, const fdds::Subscriber& subscriber) {
  fdds::DataReaderQos q = subscriber.get_default_datareader_qos();
  common_qos(q, kind, kStreamReaderDepth);
  return q;
}

int resolve_domain(std::optional<int> cli_domain, int config_domain) {
  int domain = config_domain;
  if (cli_domain) {
    domain = *cli_domain;
  } else if (const char* env = std::getenv("FLOCK_DOMAIN"); env && *env) {
    try {
      std::size_t used = 0;
      domain = std::stoi(env, &used);
      if (used != std::string(env).size()) throw std::invalid_argument(env);
    } catch (const std::exception&) {
      throw std::invalid_argument(std::string("FLOCK_DOMAIN must be an integer in [0, 232], got '") + env + "'");
    }
  }
  if (domain < 0 || domain > 232)
    throw std::invalid_argument("DDS domain must be in [0, 232], got " + std::to_string(domain));
  return domain;
}

void load_profiles_file(const std::string& path) {
  static std::mutex mutex;
  static std::set<std::string> loaded;
  std::lock_guard lock(mutex);
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Load the standard files (FASTRTPS_DEFAULT_PROFILES_FILE, DEFAULT_FASTRTPS_PROFILES.xml)
  // first: done lazily later, it would reset the default participant QoS.
  factory->load_profiles();
  if (loaded.empty()) {
    // Fast DDS loads this one itself when the library starts.
    if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); env && *env)
      loaded.insert(canonical_or_same(env));
  }
  const std::string key = canonical_or_same(path);
  if (loaded.count(key)) return;
  if (!std::filesystem::exists(path)) throw std::runtime_error("Fast DDS profile " + path + " does not exist");
  if (!ok(factory->load_XML_profiles_file(path)))
    throw std::runtime_error("Fast DDS profile " + path + " could not be loaded (see the Fast DDS log above)");
  loaded.insert(key);
}

Participant::Participant(const ParticipantSettings& s, fdds::DomainParticipantListener* listener)
    : domain_(s.domain), security_(s.security) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  // Fast DDS's own log (2.9.1 writes it on stdout by default) goes to stderr:
  // stdout is for a program's output (flock-monitor --json, for one), and DDS
  // Security reports every refused participant there.
  static std::once_flag log_once;
  std::call_once(log_once, [] {
    auto consumer = std::make_unique<fdds::StdoutErrConsumer>();
    consumer->stderr_threshold(fdds::Log::Kind::Info);
    fdds::Log::ClearConsumers();
    fdds::Log::RegisterConsumer(std::move(consumer));
  });
  // PRIVFLOCK_DDS_LOG=warning|info shows Fast DDS's own log (errors only by default).
  if (const char* level = std::getenv("PRIVFLOCK_DDS_LOG"); level && *level) {
    const std::string l = level;
    fdds::Log::SetVerbosity(l == "info" ? fdds::Log::Info : l == "warning" ? fdds::Log::Warning : fdds::Log::Error);
  }
  const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE");
  const std::string file = !s.profile.empty() ? s.profile : (env && *env) ? std::string(env) : std::string();
  fdds::DomainParticipantQos qos = factory->get_default_participant_qos();
  if (file.empty()) {
    apply_loopback(qos, s);
  } else {
    // In 2.9.1 the factory's default participant QoS does not pick up the file's
    // default profile (seen: builtin transports stayed on), so ask for it by name.
    load_profiles_file(file);
    const std::string profile = default_participant_profile(file);
    if (profile.empty()) throw std::runtime_error("Fast DDS profile " + file + " has no <participant> profile");
    if (!ok(factory->get_participant_qos_from_profile(profile, qos)))
      throw std::runtime_error("Fast DDS profile " + file + ": participant profile '" + profile + "' not found");
  }
  if (!s.name.empty()) qos.name(s.name);
  if (!s.security.empty()) apply_security(qos, check_security_dir(s.security));
  for (auto& t : qos.transport().user_transports)
    if (auto* shm = dynamic_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor*>(t.get()))
      spdlog::debug("participant SHM transport: segment {} bytes, max message {} bytes", shm->segment_size(),
                    shm->max_message_size());
  spdlog::debug("participant: {} user transport(s), builtin transports {}", qos.transport().user_transports.size(),
                qos.transport().use_builtin_transports);
  auto& discovery = qos.wire_protocol().builtin.discovery_config;
  const double lease = std::max(0.3, s.lease_s);
  discovery.leaseDuration = eprosima::fastrtps::Duration_t(lease);
  discovery.leaseDuration_announcementperiod = eprosima::fastrtps::Duration_t(lease / 3.0);
  register_type_objects();
  {
    // Created disabled (see the class comment): the factory's entity-factory
    // QoS decides, so switch autoenable off for this one creation.
    static std::mutex factory_mutex;
    std::lock_guard lock(factory_mutex);
    fdds::DomainParticipantFactoryQos fq;
    factory->get_qos(fq);
    const bool was = fq.entity_factory().autoenable_created_entities;
    fq.entity_factory().autoenable_created_entities = false;
    factory->set_qos(fq);
    participant_ = factory->create_participant(s.domain, qos, listener, fdds::StatusMask::none());
    fq.entity_factory().autoenable_created_entities = was;
    factory->set_qos(fq);
  }
  if (!participant_)
    throw std::runtime_error("cannot create a DDS participant on domain " + std::to_string(s.domain) +
                             (s.profile.empty() ? std::string() : " with profile " + s.profile) +
                             (s.security.empty() ? std::string()
                                                 : " with DDS Security from " + s.security +
                                                       " (PRIVFLOCK_DDS_LOG=warning shows Fast DDS's reason)"));
  // Both ends of the tasks topic know the worker-id filter, so the coordinator filters writer-side.
  if (!ok(participant_->register_content_filter_factory(kWorkerIdFilterClass, &WorkerIdFilterFactory::instance()))) {
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot register the worker-id content filter");
  }
  publisher_ = participant_->create_publisher(participant_->get_default_publisher_qos());
  subscriber_ = participant_->create_subscriber(participant_->get_default_subscriber_qos());
  if (!publisher_ || !subscriber_) {
    participant_->delete_contained_entities();
    factory->delete_participant(participant_);
    throw std::runtime_error("cannot create a DDS publisher/subscriber on domain " + std::to_string(s.domain));
  }
}

void Participant::enable() {
  if (enabled_.load()) return;
  std::lock_guard lock(enable_mutex_);
  if (enabled_.load()) return;
  if (!ok(participant_->enable()))
    throw std::runtime_error("cannot enable the DDS participant on domain " + std::to_string(domain_));
  enabled_.store(true);
  if (security_.empty()) return;
  // With DDS Security an endpoint the node's permissions do not allow fails to
  // enable (Fast DDS only logs it); say which, naming the permissions file.
  std::string denied;
  std::vector<fdds::DataWriter*> writers;
  publisher_->get_datawriters(writers);
  for (auto* w : writers)
    if (!w->is_enabled()) denied += std::string(denied.empty() ? "" : ", ") + "publish " + w->get_topic()->get_name();
  std::vector<fdds::DataReader*> readers;
  subscriber_->get_datareaders(readers);
  for (auto* r : readers)
    if (!r->is_enabled()) {
      const fdds::TopicDescription* t = r->get_topicdescription();
      const auto* cft = dynamic_cast<const fdds::ContentFilteredTopic*>(t);
      denied += std::string(denied.empty() ? "" : ", ") + "read " +
                (cft ? cft->get_related_topic()->get_name() : t->get_name());
    }
  if (!denied.empty())
    throw SecurityError("security file " + security_ + "/permissions.p7s does not allow this node to " + denied +
                        " (a folder of another role? see deploy/security/make-pki.sh)");
}

Participant::~Participant() {
  if (!participant_) return;
  participant_->set_listener(nullptr);
  participant_->delete_contained_entities();
  fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

fdds::Topic& Participant::topic(const std::string& name, fdds::TypeSupport type) {
  if (auto it = topics_.find(name); it != topics_.end()) return *it->second;
  register_type_objects();
  // No PID_TYPE_INFORMATION in our endpoint announcements: 2.9.1 writes it in
  // a pre-XTypes-1.3 layout that Cyclone DDS 0.10 rejects together with the
  // whole announcement (cyclonedds issue #1583), so no Cyclone endpoint would
  // ever match ours. Matching goes by type name; the TypeObjects stay
  // registered above (content filters need them) and announced (PID_TYPE_OBJECT,
  // which Cyclone skips).
  type->auto_fill_type_information(false);
  // Nor PID_TYPE_OBJECT for the two stream types (sequences of structs): 2.9.1's
  // fast-discovery-server, which has none of our types, crashed (SIGSEGV) on
  // the announcement of an endpoint carrying one, and so did a flock-monitor
  // on a Discovery Server (it receives every endpoint's announcement). The
  // TypeObjects stay registered in this process (the SQL filter works).
  if (name == kTasksTopic || name == kResultsTopic) type->auto_fill_type_object(false);
  if (!ok(type.register_type(participant_)) &&
      !participant_->find_type(type.get_type_name()).get())
    throw std::runtime_error("cannot register DDS type " + type.get_type_name());
  auto* t = participant_->create_topic(name, type.get_type_name(), participant_->get_default_topic_qos());
  if (!t) throw std::runtime_error("cannot create DDS topic " + name);
  topics_[name] = t;
  return *t;
}

fdds::ContentFilteredTopic& Participant::filtered_topic(const std::string& name, fdds::Topic& base,
                                                        const std::string& expression,
                                                        const std::vector<std::string>& parameters,
                                                        const char* filter_class) {
  if (auto it = filtered_.find(name); it != filtered_.end()) return *it->second;
  auto* t = filter_class ? participant_->create_contentfilteredtopic(name, &base, expression, parameters, filter_class)
                         : participant_->create_contentfilteredtopic(name, &base, expression, parameters);
  if (!t) throw std::runtime_error("cannot create content filter '" + expression + "' on " + base.get_name());
  filtered_[name] = t;
  return *t;
}

fdds::ContentFilteredTopic& Participant::worker_tasks_topic(const std::string& worker_id) {
  return filtered_topic(std::string(kTasksTopic) + "/" + worker_id, tasks_topic(), kWorkerIdFilterExpression,
                        {sql_quote(worker_id)}, kWorkerIdFilterClass);
}

fdds::Topic& Participant::tasks_topic() {
  return topic(kTasksTopic, fdds::TypeSupport(new idl::FlightTasksPubSubType()));
}
fdds::Topic& Participant::results_topic() {
  return topic(kResultsTopic, fdds::TypeSupport(new idl::FlightResultsPubSubType()));
}
fdds::Topic& Participant::workers_topic() {
  return topic(kWorkersTopic, fdds::TypeSupport(new idl::WorkerStatusPubSubType()));
}
fdds::Topic& Participant::progress_topic() {
  return topic(kProgressTopic, fdds::TypeSupport(new idl::RunProgressPubSubType()));
}

StatusKey status_key(std::string_view id) {
  using u128 = unsigned __int128;
  constexpr u128 kPrime = (u128{1} << 88) | 0x13b;
  u128 h = (u128{0x6c62272e07bb0142ull} << 64) | 0x62b821756295c58dull;  // FNV-1a 128 offset basis
  for (unsigned char c : id) {
    h ^= c;
    h *= kPrime;
  }
  StatusKey key;
  for (std::size_t i = 0; i < key.size(); ++i) key[i] = static_cast<std::uint8_t>(h >> (120 - 8 * i));
  return key;
}

std::string key_hex(const StatusKey& key) {
  static const char* const kHex = "0123456789abcdef";
  std::string s;
  for (auto b : key) {
    s += kHex[b >> 4];
    s += kHex[b & 15];
  }
  return s;
}

void set_key(idl::WorkerStatus& status) { status.worker_key(status_key(status.worker_id())); }
void set_key(idl::RunProgress& progress) { progress.run_key(status_key(progress.run_id())); }
bool key_matches(const idl::WorkerStatus& status) { return status.worker_key() == status_key(status.worker_id()); }
bool key_matches(const idl::RunProgress& progress) { return progress.run_key() == status_key(progress.run_id()); }

std::string sql_quote(const std::string& text) {
  if (text.find('\'') != std::string::npos)
    throw std::invalid_argument("a DDS filter parameter cannot hold a quote: " + text);
  return "'" + text + "'";
}

}  // namespace privflock::dds
