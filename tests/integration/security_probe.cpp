// flock-security-probe: an intruder for the DDS Security tests
// (tests/integration/security.sh). Joins a domain, plainly or with a node's
// security folder, reads every privflock topic and publishes forged samples on
// the topics it is told to, then prints what it saw and what its writes reached:
//   read TOPIC: refused | samples N, writers matched M
//   write TOPIC: refused | written N, readers matched M
// one line per topic (samples and matches of other participants only), and exits 0 (1 on a setup failure, 2 on a usage error or
// bad security files). The forged samples carry the id "forged" (run_id,
// worker_id, experiment_name), so a test can look for them in real outputs.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <map>
#include <mutex>
#include <set>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/rtps/common/InstanceHandle.h>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <privflock_idl/flight.h>
#include <privflock_idl/status.h>

#include "common/cli.hpp"
#include "common/dds.hpp"
#include "common/dds_security.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace pdds = privflock::dds;

using eprosima::fastrtps::rtps::GUID_t;
using eprosima::fastrtps::rtps::GuidPrefix_t;

GUID_t guid_of(const fdds::InstanceHandle_t& handle) {
  GUID_t guid;
  eprosima::fastrtps::rtps::iHandle2GUID(guid, handle);
  return guid;
}

// What a reader or writer saw, by the participant (GUID prefix) it came from:
// the probe's own writers match its own readers, and only the others count.
// Written on Fast DDS threads, read after the run.
class Seen {
 public:
  void sample(const GuidPrefix_t& from) {
    std::lock_guard lock(mutex_);
    ++samples_[from];
  }
  void matched(const GUID_t& remote) {
    std::lock_guard lock(mutex_);
    matched_.insert(remote);
  }
  long samples_not_from(const std::set<GuidPrefix_t>& self) const {
    std::lock_guard lock(mutex_);
    long n = 0;
    for (const auto& [prefix, count] : samples_)
      if (!self.count(prefix)) n += count;
    return n;
  }
  int matched_not_in(const std::set<GuidPrefix_t>& self) const {
    std::lock_guard lock(mutex_);
    int n = 0;
    for (const auto& g : matched_) n += self.count(g.guidPrefix) == 0;
    return n;
  }

 private:
  mutable std::mutex mutex_;
  std::map<GuidPrefix_t, long> samples_;
  std::set<GUID_t> matched_;
};

// Takes every sample of a reader and records where it came from.
template <class T>
class Counter : public fdds::DataReaderListener {
 public:
  Seen seen;
  void on_data_available(fdds::DataReader* reader) override {
    T sample;
    fdds::SampleInfo info;
    while (pdds::ok(reader->take_next_sample(&sample, &info)))
      if (info.valid_data) seen.sample(info.sample_identity.writer_guid().guidPrefix);
  }
  void on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& st) override {
    if (st.current_count_change > 0) seen.matched(guid_of(st.last_publication_handle));
  }
};

// Records the readers a writer matched.
class WriterCounter : public fdds::DataWriterListener {
 public:
  Seen seen;
  void on_publication_matched(fdds::DataWriter*, const fdds::PublicationMatchedStatus& st) override {
    if (st.current_count_change > 0) seen.matched(guid_of(st.last_subscription_handle));
  }
};

struct Options {
  int domain = 211;
  std::string security;
  std::string profile;
  std::vector<std::string> publish;  // tasks, results, workers, progress
  std::string target = "worker-1";   // worker_id of forged tasks
  double duration_s = 5;
  int count = 100;
};

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"flock-security-probe: an intruder for the DDS Security tests; reads every privflock topic and "
               "publishes forged samples, then prints what it saw and what its writes reached"};
  app.add_option("--domain", o.domain, "DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--security", o.security, "Join with this node folder (default: plain DDS, unauthenticated)");
  app.add_option("--profile", o.profile,
                 "Fast DDS XML profiles file (a test can set the dds.sec.* properties there, past the checks "
                 "of --security)");
  app.add_option("--publish", o.publish, "Topics to publish forged samples on: tasks, results, workers, progress")
      ->delimiter(',')
      ->check(CLI::IsMember({"tasks", "results", "workers", "progress"}));
  app.add_option("--target", o.target, "worker_id of the forged tasks (default worker-1)");
  app.add_option("--duration", o.duration_s, "Seconds to stay on the domain (default 5)")->check(CLI::Range(0.5, 600.0));
  app.add_option("--count", o.count, "Forged samples per topic, spread over the duration (default 100)")
      ->check(CLI::Range(1, 100000));
  if (const int code = privflock::parse_command_line(app, argc, argv); code >= 0) return code;
  try {
    pdds::Participant part(pdds::ParticipantSettings{o.domain, o.profile, 3.0, "flock-security-probe", o.security});
    auto& pub = part.publisher();
    auto& sub = part.subscriber();
    Counter<privflock::idl::FlightTasks> tasks;
    Counter<privflock::idl::FlightResults> results;
    Counter<privflock::idl::WorkerStatus> workers;
    Counter<privflock::idl::RunProgress> progress;
    struct Topic {
      std::string name;
      pdds::TopicKind kind;
      fdds::Topic* topic;
      fdds::DataReaderListener* listener;
      Seen* seen;
      fdds::DataReader* reader = nullptr;
      fdds::DataWriter* writer = nullptr;
      // shared_ptr: the initializer list below copies each Topic.
      std::shared_ptr<WriterCounter> writer_counter = std::make_shared<WriterCounter>();
      bool publish = false;
      long written = 0;
    };
    std::vector<Topic> topics{
        {"tasks", pdds::TopicKind::tasks, &part.tasks_topic(), &tasks, &tasks.seen},
        {"results", pdds::TopicKind::results, &part.results_topic(), &results, &results.seen},
        {"workers", pdds::TopicKind::workers, &part.workers_topic(), &workers, &workers.seen},
        {"progress", pdds::TopicKind::progress, &part.progress_topic(), &progress, &progress.seen},
    };
    for (auto& t : topics) {
      // With security, an endpoint the node's permissions deny is created but fails to enable.
      t.reader = sub.create_datareader(t.topic, pdds::reader_qos(t.kind, sub), t.listener,
                                       fdds::StatusMask::data_available() << fdds::StatusMask::subscription_matched());
      for (const auto& p : o.publish) t.publish = t.publish || p == t.name;
      if (t.publish)
        t.writer = pub.create_datawriter(t.topic, pdds::writer_qos(t.kind, pub), t.writer_counter.get(),
                                         fdds::StatusMask::publication_matched());
    }
    // Not Participant::enable(): it refuses endpoints the permissions deny, and
    // this probe wants to see them refused one by one (each stays disabled).
    if (!pdds::ok(part.participant().enable())) throw std::runtime_error("cannot enable the participant");
    const auto start = std::chrono::steady_clock::now();
    const auto period = std::chrono::duration<double>(o.duration_s * 0.8 / o.count);
    for (int i = 0; i < o.count; ++i) {
      for (auto& t : topics) {
        if (!t.writer || !t.writer->is_enabled()) continue;
        bool ok = false;
        if (t.kind == pdds::TopicKind::tasks) {
          privflock::idl::FlightTasks s;
          s.worker_id(o.target);
          s.tasks().resize(1);
          s.tasks()[0].run_id("forged");
          s.tasks()[0].task_id(1'000'000 + i);
          s.tasks()[0].worker_id(o.target);
          s.tasks()[0].attempt(1);
          s.tasks()[0].spec().flight_json("{}");
          ok = t.writer->write(&s);
        } else if (t.kind == pdds::TopicKind::results) {
          privflock::idl::FlightResults s;
          s.worker_id("forged");
          s.results().resize(1);
          s.results()[0].run_id("forged");
          s.results()[0].task_id(i);
          s.results()[0].attempt(1);
          s.results()[0].worker_id("forged");
          ok = t.writer->write(&s);
        } else if (t.kind == pdds::TopicKind::workers) {
          privflock::idl::WorkerStatus s;
          s.worker_id("forged");
          s.host("forged");
          s.slots(8);
          s.free_slots(8);
          s.accepting(8);
          s.sequence_number(i + 1);
          pdds::set_key(s);
          ok = t.writer->write(&s);
        } else {
          privflock::idl::RunProgress s;
          s.run_id("forged");
          s.experiment_name("forged");
          s.phase(privflock::idl::PHASE_EVOLVING);
          s.generation(i);
          pdds::set_key(s);
          ok = t.writer->write(&s);
        }
        if (ok) ++t.written;
      }
      std::this_thread::sleep_until(start + period * (i + 1));
    }
    std::this_thread::sleep_until(start + std::chrono::duration<double>(o.duration_s));
    // This participant's GUID prefixes: with DDS Security its endpoints'
    // guid() keeps the prefix from before authentication, while the wire (and
    // DomainParticipant::guid()) use the one derived from the certificate.
    std::set<GuidPrefix_t> self{part.participant().guid().guidPrefix};
    for (auto& t : topics) {
      if (t.reader) self.insert(t.reader->guid().guidPrefix);
      if (t.writer) self.insert(t.writer->guid().guidPrefix);
    }
    for (auto& t : topics) {
      if (!t.reader || !t.reader->is_enabled()) {
        std::printf("read %s: refused\n", t.name.c_str());
      } else {
        std::printf("read %s: samples %ld, writers matched %d\n", t.name.c_str(), t.seen->samples_not_from(self),
                    t.seen->matched_not_in(self));
      }
      if (!t.publish) continue;
      if (!t.writer || !t.writer->is_enabled()) {
        std::printf("write %s: refused\n", t.name.c_str());
      } else {
        std::printf("write %s: written %ld, readers matched %d\n", t.name.c_str(), t.written,
                    t.writer_counter->seen.matched_not_in(self));
      }
    }
    std::fflush(stdout);
    for (auto& t : topics) {
      if (t.reader) sub.delete_datareader(t.reader);
      if (t.writer) pub.delete_datawriter(t.writer);
    }
    return 0;
  } catch (const pdds::SecurityError& e) {
    std::fprintf(stderr, "flock-security-probe: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flock-security-probe: %s\n", e.what());
    return 1;
  }
}
