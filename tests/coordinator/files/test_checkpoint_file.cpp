// The checkpoint container: a damaged state document is a std::runtime_error naming the checkpoint.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "coordinator/files/byte_io.hpp"
#include "coordinator/files/checkpoint_file.hpp"

namespace privflock {
namespace {

// A container holding `state_text` as its state document and no blobs, with a correct checksum.
std::string container(const std::string& state_text) {
  ByteWriter w;
  w.raw("PFCKPT01");
  w.sized(state_text);
  w.u64(0);
  w.u64(std::strtoull(fnv1a_hex(w.bytes()).c_str(), nullptr, 16));
  return w.take();
}

// A number beyond a double's range in the state document is the documented std::runtime_error, like a
// syntax error, not a JSON library exception (found by fuzzing).
TEST(CheckpointFileTest, BadStateDocumentIsRuntimeError) {
  for (const char* text : {R"({"run_wall_s": 1e309})", R"({"run_wall_s": )"}) {
    try {
      decode_checkpoint(container(text), "state.ckpt");
      FAIL() << "no error for " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("checkpoint state.ckpt: bad state document"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_EQ(decode_checkpoint(container(R"({"run_wall_s": 1e308})"), "state.ckpt").state["run_wall_s"], 1e308);
}

}  // namespace
}  // namespace privflock
