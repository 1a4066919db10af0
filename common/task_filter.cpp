#include "common/task_filter.hpp"

#include <cstdint>
#include <cstring>

#include <fastcdr/Cdr.h>
#include <fastcdr/FastBuffer.h>
#include <fastcdr/exceptions/Exception.h>

namespace privflock::dds {

using eprosima::fastrtps::types::ReturnCode_t;

bool WorkerIdFilter::evaluate(const SerializedPayload& payload, const FilterSampleInfo&, const GUID_t&) const {
  if (payload.data == nullptr || payload.length < 4) return false;
  try {
    // FlightTasks begins with string worker_id: its length, then its bytes and a NUL.
    eprosima::fastcdr::FastBuffer buffer(reinterpret_cast<char*>(payload.data), payload.length);
    eprosima::fastcdr::Cdr cdr(buffer, eprosima::fastcdr::Cdr::DEFAULT_ENDIAN, eprosima::fastcdr::Cdr::DDS_CDR);
    cdr.read_encapsulation();
    std::string worker_id;
    cdr >> worker_id;
    return worker_id == worker_id_;
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  }
}

ReturnCode_t WorkerIdFilterFactory::create_content_filter(const char* filter_class_name, const char* type_name,
                                                          const eprosima::fastdds::dds::TopicDataType*,
                                                          const char* filter_expression,
                                                          const ParameterSeq& filter_parameters,
                                                          eprosima::fastdds::dds::IContentFilter*& filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, kWorkerIdFilterClass) != 0)
    return ReturnCode_t::RETCODE_UNSUPPORTED;
  if (type_name == nullptr || std::strcmp(type_name, "privflock::idl::FlightTasks") != 0)
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  // A null expression means "new parameters for an existing filter".
  if (filter_expression != nullptr && std::strcmp(filter_expression, kWorkerIdFilterExpression) != 0)
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  if (filter_parameters.length() != 1 || filter_parameters[0] == nullptr) return ReturnCode_t::RETCODE_BAD_PARAMETER;
  std::string id = filter_parameters[0];
  if (id.size() >= 2 && id.front() == '\'' && id.back() == '\'') id = id.substr(1, id.size() - 2);
  delete static_cast<WorkerIdFilter*>(filter_instance);
  filter_instance = new WorkerIdFilter(std::move(id));
  return ReturnCode_t::RETCODE_OK;
}

ReturnCode_t WorkerIdFilterFactory::delete_content_filter(const char* filter_class_name,
                                                          eprosima::fastdds::dds::IContentFilter* filter_instance) {
  if (filter_class_name == nullptr || std::strcmp(filter_class_name, kWorkerIdFilterClass) != 0)
    return ReturnCode_t::RETCODE_UNSUPPORTED;
  delete static_cast<WorkerIdFilter*>(filter_instance);
  return ReturnCode_t::RETCODE_OK;
}

WorkerIdFilterFactory& WorkerIdFilterFactory::instance() {
  static WorkerIdFilterFactory factory;
  return factory;
}

}  // namespace privflock::dds
