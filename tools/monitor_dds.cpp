#include "tools/monitor_dds.hpp"

#include <cstdio>
#include <stdexcept>

#include <fastdds/dds/core/status/LivelinessChangedStatus.hpp>
#include <fastdds/dds/core/status/SubscriptionMatchedStatus.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <privflock_idl/status.h>

namespace privflock::monitor {

namespace fdds = eprosima::fastdds::dds;

std::string handle_key(const eprosima::fastrtps::rtps::InstanceHandle_t& h) {
  static const char* const kHex = "0123456789abcdef";
  std::string s;
  s.reserve(32);
  for (int i = 0; i < 16; ++i) {
    const auto b = static_cast<unsigned char>(h.value[i]);
    s += kHex[b >> 4];
    s += kHex[b & 15];
  }
  return s;
}

DdsFeed::DdsFeed(const dds::ParticipantSettings& settings, double worker_lease_s)
    : participant_(settings), state_(worker_lease_s) {
  auto& sub = participant_.subscriber();
  fdds::StatusMask mask = fdds::StatusMask::data_available();
  mask << fdds::StatusMask::subscription_matched() << fdds::StatusMask::liveliness_changed();
  // Create both topics before either reader, so no callback races topic creation.
  auto& workers = participant_.workers_topic();
  auto& progress = participant_.progress_topic();
  workers_reader_ = sub.create_datareader(&workers, dds::reader_qos(dds::TopicKind::workers, sub), this, mask);
  progress_reader_ = sub.create_datareader(&progress, dds::reader_qos(dds::TopicKind::progress, sub), this, mask);
  if (!workers_reader_ || !progress_reader_) throw std::runtime_error("cannot create the monitor's DDS readers");
  participant_.enable();
}

DdsFeed::~DdsFeed() {
  // Stop callbacks before the state goes; the participant deletes the readers.
  if (workers_reader_) workers_reader_->set_listener(nullptr);
  if (progress_reader_) progress_reader_->set_listener(nullptr);
}

TimePoint DdsFeed::last_discovery() const {
  std::lock_guard lock(mutex_);
  return std::max(last_matched_, state_.last_new_instance());
}

void DdsFeed::on_data_available(fdds::DataReader* reader) {
  fdds::SampleInfo info;
  const bool is_workers = reader == workers_reader_;
  idl::WorkerStatus ws;
  idl::RunProgress rp;
  for (;;) {
    const bool got = is_workers ? dds::ok(reader->take_next_sample(&ws, &info))
                                : dds::ok(reader->take_next_sample(&rp, &info));
    if (!got) break;
    const auto now = Clock::now();
    const std::string instance = handle_key(info.instance_handle);
    const std::string writer = handle_key(info.publication_handle);
    std::lock_guard lock(mutex_);
    if (info.valid_data) {
      if (is_workers) {
        instance_keys_[instance] = ws.worker_id();
        state_.on_worker_sample(ws, writer, now);
      } else {
        instance_keys_[instance] = rp.run_id();
        state_.on_run_sample(rp, writer, now);
      }
      continue;
    }
    auto key = instance_keys_.find(instance);
    if (key == instance_keys_.end()) continue;
    if (info.instance_state == fdds::NOT_ALIVE_DISPOSED_INSTANCE_STATE) {
      if (is_workers) state_.on_worker_disposed(key->second, now);
      else state_.on_run_disposed(key->second, now);
    } else if (info.instance_state == fdds::NOT_ALIVE_NO_WRITERS_INSTANCE_STATE) {
      // Rare in 2.9.1 (no sample arrives when a writer is lost): treat as the instance's writer gone.
      if (is_workers) {
        auto it = state_.workers().find(key->second);
        if (it != state_.workers().end()) state_.on_writer_gone(it->second.writer, "no writers left", now);
      } else {
        auto it = state_.runs().find(key->second);
        if (it != state_.runs().end()) state_.on_writer_gone(it->second.writer, "no writers left", now);
      }
    }
  }
}

void DdsFeed::on_subscription_matched(fdds::DataReader*, const fdds::SubscriptionMatchedStatus& status) {
  const auto now = Clock::now();
  std::lock_guard lock(mutex_);
  if (status.current_count_change > 0) last_matched_ = now;
  if (status.current_count_change < 0)
    state_.on_writer_gone(handle_key(status.last_publication_handle), "writer unmatched: participant lease expired",
                          now);
}

void DdsFeed::on_liveliness_changed(fdds::DataReader*, const fdds::LivelinessChangedStatus& status) {
  if (status.not_alive_count_change <= 0 && status.alive_count_change >= 0) return;
  const auto now = Clock::now();
  std::lock_guard lock(mutex_);
  state_.on_writer_gone(handle_key(status.last_publication_handle), "liveliness lost", now);
}

}  // namespace privflock::monitor
