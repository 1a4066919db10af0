// Publishes a run's progress on "privflock/progress" (TRANSIENT_LOCAL, keyed by
// run id, KEEP_LAST 1): a monitor that joins late sees the latest state at once.
// The run loop calls publish() after every flight and generation.
#pragma once

#include <memory>
#include <string>

#include <privflock_idl/status.h>

#include "common/dds.hpp"

namespace eprosima::fastdds::dds {
class DataWriter;
}

namespace privflock {

class ProgressPublisher {
 public:
  // Publishes through `participant` (e.g. DdsEvaluator::participant()), which
  // must outlive this object. Throws std::runtime_error when DDS fails.
  ProgressPublisher(dds::Participant& participant, std::string run_id);
  // Joins the domain with a participant of its own (runs with a LocalEvaluator).
  ProgressPublisher(const dds::ParticipantSettings& settings, std::string run_id);
  // Waits briefly for the last publication to be acknowledged.
  ~ProgressPublisher();
  ProgressPublisher(const ProgressPublisher&) = delete;
  ProgressPublisher& operator=(const ProgressPublisher&) = delete;

  // Publishes `progress` with its run id set to this run's and its
  // calibration digest to this process's (worker/calibration.hpp). False when the
  // write failed (logged); never throws. One thread at a time.
  bool publish(idl::RunProgress progress);

  const std::string& run_id() const { return run_id_; }

 private:
  std::unique_ptr<dds::Participant> own_;  // set by the second constructor
  dds::Participant* participant_;
  std::string run_id_;
  eprosima::fastdds::dds::DataWriter* writer_ = nullptr;  // owned by the participant
};

}  // namespace privflock
