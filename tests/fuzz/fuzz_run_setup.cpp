// Fuzz target: the run setup a component decodes from its ScenarioAssignment (a RunSetup in
// protobuf text format, common::decode_run_setup). A setup it accepts must encode again to a
// setup that decodes to the same encoding: the orchestrator and the components agree exactly.
#include <cstdint>
#include <string>

#include "busride/common/error.hpp"
#include "busride/scenario/run_setup.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string input(reinterpret_cast<const char*>(data), size);
  busride::common::distributed_setup d;
  try {
    d = busride::common::decode_run_setup(input, "fuzz");
  } catch (const busride::common::input_error&) {
    return 0;  // the decoder's intended answer to a bad setup
  }
  const auto text = busride::common::encode_run_setup(d);
  try {
    busride::fuzz::require(
        busride::common::encode_run_setup(busride::common::decode_run_setup(text, "again")) == text,
        "an accepted setup does not encode to itself");
  } catch (const busride::common::input_error& e) {
    busride::fuzz::fail(std::string("an accepted setup, encoded, is rejected: ") + e.what());
  }
  return 0;
}
