// Content filters over real Fast DDS participants (DDS domain 189), now that
// endpoints announce no TypeInformation (common/dds.cpp): the worker-id filter
// a flock-worker reads its tasks through, and the built-in SQL filter, which
// needs the registered TypeObjects. Each reader gets exactly its tasks.
#include <chrono>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <fastdds/dds/core/status/PublicationMatchedStatus.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <privflock_idl/flight.h>

#include "common/dds.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace pdds = privflock::dds;
using namespace std::chrono_literals;

constexpr int kDomain = 189;

pdds::ParticipantSettings settings(const char* name) {
  pdds::ParticipantSettings s;
  s.domain = kDomain;
  s.name = name;
  return s;
}

// The worker ids of every task a reader takes within `wait`, once `want` arrived.
std::vector<std::string> take_tasks(fdds::DataReader* reader, std::size_t want, std::chrono::milliseconds wait) {
  std::vector<std::string> got;
  const auto end = std::chrono::steady_clock::now() + wait;
  while (std::chrono::steady_clock::now() < end) {
    privflock::idl::FlightTasks sample;
    fdds::SampleInfo info;
    const auto take = [&] {
      while (pdds::ok(reader->take_next_sample(&sample, &info)))
        if (info.valid_data)
          for (const auto& t : sample.tasks()) got.push_back(t.worker_id() + "/" + std::to_string(t.task_id()));
    };
    take();
    if (got.size() >= want) {
      std::this_thread::sleep_for(300ms);  // anything more that should not come
      take();
      break;
    }
    std::this_thread::sleep_for(20ms);
  }
  return got;
}

TEST(DdsFilters, WorkerIdAndSqlFiltersPassOnlyTheirTasks) {
  pdds::Participant coordinator(settings("filter-coordinator"));
  auto* writer = coordinator.publisher().create_datawriter(
      &coordinator.tasks_topic(), pdds::writer_qos(pdds::TopicKind::tasks, coordinator.publisher()));
  ASSERT_NE(writer, nullptr);

  pdds::Participant worker(settings("filter-worker"));
  auto* by_id = worker.subscriber().create_datareader(&worker.worker_tasks_topic("w-a"),
                                                      pdds::reader_qos(pdds::TopicKind::tasks, worker.subscriber()));
  pdds::Participant tool(settings("filter-tool"));
  auto& sql = tool.filtered_topic("privflock/tasks/sql", tool.tasks_topic(), "worker_id = %0 OR worker_id = %1",
                                  {pdds::sql_quote("w-b"), pdds::sql_quote("w-x")});
  auto* by_sql = tool.subscriber().create_datareader(&sql, pdds::reader_qos(pdds::TopicKind::tasks, tool.subscriber()));
  ASSERT_NE(by_id, nullptr);
  ASSERT_NE(by_sql, nullptr);
  coordinator.enable();
  worker.enable();
  tool.enable();

  fdds::PublicationMatchedStatus matched;
  for (int i = 0; i < 200; ++i) {
    writer->get_publication_matched_status(matched);
    if (matched.current_count == 2) break;
    std::this_thread::sleep_for(25ms);
  }
  ASSERT_EQ(matched.current_count, 2) << "the two filtered readers did not match the tasks writer";

  // One sample per worker with three tasks, then one with a single task.
  unsigned long long id = 0;
  for (const char* w : {"w-a", "w-b", "w-c"}) {
    privflock::idl::FlightTasks sample;
    sample.worker_id(w);
    for (unsigned attempt = 1; attempt <= 3; ++attempt) {
      privflock::idl::FlightTask t;
      t.run_id("filter-run");
      t.task_id(++id);
      t.worker_id(w);
      t.attempt(attempt);
      sample.tasks().push_back(t);
    }
    ASSERT_TRUE(writer->write(&sample));
  }
  for (const char* w : {"w-c", "w-b", "w-a"}) {
    privflock::idl::FlightTasks sample;
    sample.worker_id(w);
    sample.tasks().resize(1);
    sample.tasks()[0].worker_id(w);
    sample.tasks()[0].task_id(++id);
    ASSERT_TRUE(writer->write(&sample));
  }

  EXPECT_EQ(take_tasks(by_id, 4, 10s), (std::vector<std::string>{"w-a/1", "w-a/2", "w-a/3", "w-a/12"}));
  EXPECT_EQ(take_tasks(by_sql, 4, 10s), (std::vector<std::string>{"w-b/4", "w-b/5", "w-b/6", "w-b/11"}));
}

}  // namespace
