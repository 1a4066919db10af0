#include "coordinator/cluster/progress_publisher.hpp"

#include <stdexcept>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <spdlog/spdlog.h>

#include "worker/calibration.hpp"

namespace privflock {

namespace fdds = eprosima::fastdds::dds;

namespace {

fdds::DataWriter* progress_writer(dds::Participant& participant) {
  auto& pub = participant.publisher();
  auto* writer = pub.create_datawriter(&participant.progress_topic(), dds::writer_qos(dds::TopicKind::progress, pub));
  if (!writer) throw std::runtime_error("cannot create the run progress writer");
  return writer;
}

}  // namespace

ProgressPublisher::ProgressPublisher(dds::Participant& participant, std::string run_id)
    : participant_(&participant), run_id_(std::move(run_id)) {
  writer_ = progress_writer(*participant_);
}

ProgressPublisher::ProgressPublisher(const dds::ParticipantSettings& settings, std::string run_id)
    : own_(std::make_unique<dds::Participant>(settings)), participant_(own_.get()), run_id_(std::move(run_id)) {
  writer_ = progress_writer(*participant_);
  participant_->enable();
}

ProgressPublisher::~ProgressPublisher() {
  if (!writer_) return;
  // The last sample says the run finished: give every matched reader up to
  // 5 s to acknowledge it (returns as soon as all have) before the writer goes.
  // 1 s was too short on a loaded machine: a following monitor missed the end.
  writer_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  participant_->publisher().delete_datawriter(writer_);
}

bool ProgressPublisher::publish(idl::RunProgress progress) {
  progress.run_id(run_id_);
  dds::set_key(progress);
  progress.calibration_digest(calibration().digest);
  participant_->enable();  // a shared participant may not have started yet
  if (writer_->write(&progress)) return true;
  spdlog::warn("cannot publish the progress of run {}", run_id_);
  return false;
}

}  // namespace privflock
