// Scenario reader: loadScenarioString on arbitrary YAML; relative paths (robots, recordings) resolve against
// the repository's scenarios/ folder, as the seeds (its files) expect.
#include <string>

#include "fuzz_support.hpp"
#include "riskspace/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string yaml = riskspace::fuzz::text(data, size);
  riskspace::fuzz::refuseOnlyWithError(
      [&] { riskspace::loadScenarioString(yaml, "fuzz_scenario.yaml", RISKSPACE_FUZZ_SOURCE_DIR "/scenarios"); });
  return 0;
}
