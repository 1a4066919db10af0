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
std::unique_ptr<Payload> serialize(const std::string& run, std::uint64_t id, const std::string& worker) {
  privflock::idl::FlightTask task;
  task.run_id(run);
  task.task_id(id);
  task.worker_id(worker);
  task.attempt(2);
  task.spec().flight_json(R"({"robots": 9})");
  task.spec().genes(std::vector<double>(16, 0.5));
  privflock::idl::FlightTaskPubSubType type;
  auto payload = std::make_unique<Payload>(type.getSerializedSizeProvider(&task)());
  EXPECT_TRUE(type.serialize(&task, payload.get()));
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
  // Field alignment does not depend on the run id's length.
  for (std::size_t n = 0; n < 9; ++n) EXPECT_TRUE(passes(f, serialize(std::string(n, 'r'), 123456789, "w-2"))) << n;
}

TEST(WorkerIdFilter, RejectsTruncatedOrForeignPayloads) {
  const WorkerIdFilter f("w-2");
  const auto p = serialize("run-a", 7, "w-2");
  for (std::uint32_t len : {0u, 3u, 4u, 10u, 20u}) {
    Payload cut(p->max_size);
    ASSERT_TRUE(cut.copy(p.get()));
    cut.length = len;
    EXPECT_FALSE(passes(f, cut)) << len;
  }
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
  ASSERT_EQ(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightTask", nullptr,
                                          privflock::dds::kWorkerIdFilterExpression, params, filter),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  ASSERT_NE(filter, nullptr);
  EXPECT_EQ(static_cast<WorkerIdFilter*>(filter)->worker_id(), "w-1");  // quotes stripped
  // New parameters for the same filter (expression null).
  params[0] = "w-9";
  ASSERT_EQ(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightTask", nullptr,
                                          nullptr, params, filter),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(static_cast<WorkerIdFilter*>(filter)->worker_id(), "w-9");
  fdds::IContentFilter* other = nullptr;
  // Another type, another expression, no parameter: refused, nothing created.
  EXPECT_NE(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightResult",
                                          nullptr, privflock::dds::kWorkerIdFilterExpression, params, other),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_NE(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightTask", nullptr,
                                          "attempt > 1", params, other),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  params.length(0);
  EXPECT_NE(factory.create_content_filter(privflock::dds::kWorkerIdFilterClass, "privflock::idl::FlightTask", nullptr,
                                          privflock::dds::kWorkerIdFilterExpression, params, other),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
  EXPECT_EQ(other, nullptr);
  EXPECT_EQ(factory.delete_content_filter(privflock::dds::kWorkerIdFilterClass, filter),
            eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK);
}

}  // namespace
