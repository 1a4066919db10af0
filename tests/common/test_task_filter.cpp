// The worker-id content filter reads worker_id from serialized FlightTasks.
#include "common/task_filter.hpp"

#include <memory>

#include <gtest/gtest.h>
#include <privflock_idl/flightPubSubTypes.h>

#include <fastdds/dds/core/LoanableSequence.hpp>

namespace {

using privflock::dds::WorkerIdFilter;
using privflock::dds::WorkerIdFilterFactory;
namespace fdds = eprosima::fastdds::dds;

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

// SerializedPayload_t copies are shallow (a copy frees the same buffer twice): held by unique_ptr.
// A FlightTasks sample for `worker` with `count` tasks of run `run`, each naming `element_worker`.
std::unique_ptr<Payload> serialize(const std::string& run, std::uint64_t id, const std::string& worker,
                                   int count = 1, const std::string& element_worker = "") {
  privflock::idl::FlightTasks sample;
  sample.worker_id(worker);
  for (int i = 0; i < count; ++i) {
    privflock::idl::FlightTask task;
    task.run_id(run);
    task.task_id(id + static_cast<std::uint64_t>(i));
    task.worker_id(element_worker.empty() ? worker : element_worker);
    task.attempt(2);
    task.spec().flight_json(R"({"robots": 9})");
    task.spec().genes(std::vector<double>(16, 0.5));
    sample.tasks().push_back(task);
  }
  privflock::idl::FlightTasksPubSubType type;
  auto payload = std::make_unique<Payload>(type.getSerializedSizeProvider(&sample)());
  EXPECT_TRUE(type.serialize(&sample, payload.get()));
  return payload;
}

bool passes(const WorkerIdFilter& f, const Payload& p) {
  return f.evaluate(p, {}, eprosima::fastrtps::rtps::GUID_t::unknown());
}
bool passes(const WorkerIdFilter& f, const std::unique_ptr<Payload>& p) { return passes(f, *p); }

TEST(WorkerIdFilter, PassesOnlyTheAssignedWorker) {
  const WorkerIdFilter f("w-2");
  EXPECT_TRUE(passes(f, serialize("run-a", 7, "w-2")));
  EXPECT_FALSE(passes(f, serialize("run-a", 7, "w-20")));
  EXPECT_FALSE(passes(f, serialize("run-a", 7, "w-")));
  EXPECT_FALSE(passes(f, serialize("w-2", 7, "other")));  // the id in another field does not count
  EXPECT_FALSE(passes(f, serialize("run-a", 7, "other", 3, "w-2")));  // only the sample's worker_id counts
  EXPECT_TRUE(passes(f, serialize("run-a", 7, "w-2", 5)));
  EXPECT_TRUE(passes(f, serialize("run-a", 7, "w-2", 0)));
  for (std::size_t n = 0; n < 9; ++n) EXPECT_TRUE(passes(f, serialize(std::string(n, 'r'), 123456789, "w-2"))) << n;
}

TEST(WorkerIdFilter, RejectsTruncatedOrForeignPayloads) {
  const WorkerIdFilter f("w-2");
  const auto p = serialize("run-a", 7, "w-2");
  // Encapsulation (4 bytes), worker_id's length (4) and "w-2\0" (4): cut anywhere
  // in there, it does not pass; cut after it, the filter has what it reads (the
  // reader's deserialisation refuses the rest).
  for (std::uint32_t len : {0u, 3u, 4u, 8u, 10u, 11u}) {
    Payload cut(p->max_size);
    ASSERT_TRUE(cut.copy(p.get()));
    cut.length = len;
    EXPECT_FALSE(passes(f, cut)) << len;
  }
  Payload whole_id(p->max_size);
  ASSERT_TRUE(whole_id.copy(p.get()));
  whole_id.length = 12;
  EXPECT_TRUE(passes(f, whole_id));
  Payload garbage(64);
  garbage.length = 64;
  for (std::uint32_t i = 0; i < 64; ++i) garbage.data[i] = 0xff;
  EXPECT_FALSE(passes(f, garbage));
}

TEST(WorkerIdFilterFactory, CreatesUpdatesAndRejects) {
  auto& factory = WorkerIdFilterFactory::instance();
  fdds::LoanableSequence<const char*> params;
  params.length(1);
  params[0] = "'w-1'";
  fdds::IContentFilter* filter = nullptr;
  ASSERT_EQ(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightTasks", nullptr,
                                          privflock::dds::kWorkerIdFilterExpression, params, filter),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  ASSERT_NE(filter, nullptr);
  EXPECT_EQ(static_cast<WorkerIdFilter*>(filter)->worker_id(), "w-1");  // quotes stripped
  // New parameters for the same filter (expression null).
  params[0] = "w-9";
  ASSERT_EQ(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightTasks", nullptr,
                                          nullptr, params, filter),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(static_cast<WorkerIdFilter*>(filter)->worker_id(), "w-9");
  fdds::IContentFilter* other = nullptr;
  // Another type, another expression, no parameter: refused, nothing created.
  EXPECT_NE(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightTask",
                                          nullptr, privflock::dds::kWorkerIdFilterExpression, params, other),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_NE(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightTasks", nullptr,
                                          "attempt > 1", params, other),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  params.length(0);
  EXPECT_NE(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightTasks", nullptr,
                                          privflock::dds::kWorkerIdFilterExpression, params, other),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(other, nullptr);
  EXPECT_EQ(factory.delete_content_filter(privflock::dds::kWorkerIdFilterClass, filter),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
}

}  // namespace
