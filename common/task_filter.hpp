// The content filter that gives each worker only the tasks assigned to it
// (docs/design.md "DDS": assignments addressed to one worker).
//
// Why not the built-in SQL filter ("worker_id = %0"): in Fast DDS 2.9.1 it
// turns every sample into DynamicData and throws and catches exceptions while
// doing so, once per task per filtering reader, inside the coordinator's
// write() (the filtering is writer-side). That cost grows with the number of
// workers. This filter reads worker_id, the first field of a FlightTasks
// sample, straight from the serialized bytes instead.
//
// Every dds::Participant registers it (class kWorkerIdFilterClass), so both
// ends of the tasks topic know it and the writer can filter.
#pragma once

#include <string>

#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace privflock::dds {

inline constexpr const char* kWorkerIdFilterClass = "PRIVFLOCK_WORKER_ID";
inline constexpr const char* kWorkerIdFilterExpression = "worker_id = %0";

// Passes the idl::FlightTasks samples whose worker_id equals one id.
class WorkerIdFilter final : public eprosima::fastdds::dds::IContentFilter {
 public:
  explicit WorkerIdFilter(std::string worker_id) : worker_id_(std::move(worker_id)) {}
  // False for another worker's tasks and for a payload that is not a FlightTasks.
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo& info,
                const GUID_t& reader) const override;
  const std::string& worker_id() const { return worker_id_; }

 private:
  std::string worker_id_;
};

// Makes WorkerIdFilters: expression kWorkerIdFilterExpression, one parameter
// (the worker id, optionally in single quotes), type privflock::idl::FlightTasks.
class WorkerIdFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(const char* filter_class_name, const char* type_name,
                                     const eprosima::fastdds::dds::TopicDataType* data_type,
                                     const char* filter_expression, const ParameterSeq& filter_parameters,
                                     eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(const char* filter_class_name,
                                     eprosima::fastdds::dds::IContentFilter* filter_instance) override;
  static WorkerIdFilterFactory& instance();
};

}  // namespace privflock::dds
