// URDF reader: loadUrdfString on arbitrary XML, without a sidecar; meshes resolve against the repository's
// data/robots (package:// through data/robots/meshes), so that a seed's <mesh> is read.
#include <optional>
#include <string>

#include "fuzz_support.hpp"
#include "riskspace/urdf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const riskspace::UrdfOptions options = [] {
    riskspace::UrdfOptions o;
    o.use_sidecar = false;
    o.use_package_path_env = false;
    o.urdf_dir = RISKSPACE_FUZZ_DATA_DIR "/robots";
    o.package_path = {RISKSPACE_FUZZ_DATA_DIR "/robots/meshes"};
    return o;
  }();
  const std::string xml = riskspace::fuzz::text(data, size);
  riskspace::fuzz::refuseOnlyWithError([&] { riskspace::loadUrdfString(xml, "fuzz.urdf", std::nullopt, "", options); });
  return 0;
}
