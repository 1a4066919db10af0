// The generated DDS types serialise and deserialise through their type support.
#include <gtest/gtest.h>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <privflock_idl/flightPubSubTypes.h>

// A flight result survives CDR serialisation bit for bit.
TEST(Idl, FlightResultCdrRoundTrip) {
  privflock::idl::FlightResult in;
  in.run_id("run-1");
  in.task_id(42);
  in.worker_id("w1");
  in.status(privflock::idl::RESULT_OK);
  in.leader_id(3);
  in.metrics({1.0, 2.5, -3.0});
  in.robots(9);
  in.observation_samples(2);
  in.observations(std::vector<float>(2 * 9 * 3, 0.25f));
  in.wall_time_s(0.125);

  privflock::idl::FlightResultPubSubType type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(&in)());
  ASSERT_TRUE(type.serialize(&in, &payload));
  privflock::idl::FlightResult out;
  ASSERT_TRUE(type.deserialize(&payload, &out));
  EXPECT_EQ(out, in);
}
