// Denavit-Hartenberg YAML reader: loadDhYamlString on arbitrary text.
#include <string>

#include "fuzz_support.hpp"
#include "riskspace/dh.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string yaml = riskspace::fuzz::text(data, size);
  riskspace::fuzz::refuseOnlyWithError([&] { riskspace::loadDhYamlString(yaml, "fuzz_dh.yaml"); });
  return 0;
}
