// flock-monitor's DDS side: readers on "privflock/workers" and
// "privflock/progress" with reader_qos(...) (RELIABLE + TRANSIENT_LOCAL, so a
// late joiner gets every writer's current state) feeding a MonitorState.
//
// What reaches the state:
// - every valid sample (with the writer's GUID as its `writer`);
// - a disposed instance (worker: left);
// - liveliness lost or a writer unmatched (on_writer_gone: the workers and runs
//   that writer published become lost / coordinator gone). A SIGKILLed worker
//   is unmatched when its participant lease (flock-worker --lease) expires.
#pragma once

#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <string>

#include <fastdds/dds/subscriber/DataReaderListener.hpp>

#include "common/dds.hpp"
#include "tools/monitor_state.hpp"

namespace privflock::monitor {

class DdsFeed : public eprosima::fastdds::dds::DataReaderListener {
 public:
  // Joins `settings.domain` and starts reading. Throws std::runtime_error when DDS fails.
  DdsFeed(const dds::ParticipantSettings& settings, double worker_lease_s);
  ~DdsFeed() override;
  DdsFeed(const DdsFeed&) = delete;
  DdsFeed& operator=(const DdsFeed&) = delete;

  // Runs `f(state)` under the state's mutex (any thread).
  template <class F>
  auto with_state(F&& f) {
    std::lock_guard lock(mutex_);
    return f(state_);
  }
  // When a new instance or a new matched writer was last seen (epoch when never).
  TimePoint last_discovery() const;
  int domain() const { return participant_.domain(); }

  // Fast DDS listener threads; touch state_, instance_keys_, last_matched_ under mutex_.
  void on_data_available(eprosima::fastdds::dds::DataReader* reader) override;
  void on_subscription_matched(eprosima::fastdds::dds::DataReader* reader,
                               const eprosima::fastdds::dds::SubscriptionMatchedStatus& status) override;
  void on_liveliness_changed(eprosima::fastdds::dds::DataReader* reader,
                             const eprosima::fastdds::dds::LivelinessChangedStatus& status) override;

 private:
  // Constant after construction.
  dds::Participant participant_;
  eprosima::fastdds::dds::DataReader* workers_reader_ = nullptr;   // owned by participant_
  eprosima::fastdds::dds::DataReader* progress_reader_ = nullptr;

  // Guarded by mutex_.
  mutable std::mutex mutex_;
  MonitorState state_;
  std::map<std::string, std::string> instance_keys_;  // instance handle bytes -> worker / run id
  TimePoint last_matched_{};
};

// A DDS handle / GUID as an opaque string key (hex).
std::string handle_key(const eprosima::fastrtps::rtps::InstanceHandle_t& h);

}  // namespace privflock::monitor
