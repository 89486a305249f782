// The URDF sidecar reader (<stem>.riskspace.yaml): arbitrary YAML applied to a built-in robot's URDF, the
// Panda's when the text names a Panda link ("panda_link"), else the UR5e's (so that both sidecar seeds load).
#include <string>

#include "fuzz_support.hpp"
#include "riskspace/robots.hpp"
#include "riskspace/urdf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string ur5e = riskspace::builtinRobotFile("ur5e.urdf");
  static const std::string panda = riskspace::builtinRobotFile("panda.urdf");
  static const riskspace::UrdfOptions options = [] {
    riskspace::UrdfOptions o;
    o.use_package_path_env = false;
    o.urdf_dir = RISKSPACE_FUZZ_DATA_DIR "/robots";
    o.package_path = {RISKSPACE_FUZZ_DATA_DIR "/robots/meshes"};
    return o;
  }();
  const std::string yaml = riskspace::fuzz::text(data, size);
  const bool is_panda = yaml.find("panda_link") != std::string::npos;
  riskspace::fuzz::refuseOnlyWithError([&] {
    riskspace::loadUrdfString(is_panda ? panda : ur5e, is_panda ? "panda.urdf" : "ur5e.urdf", yaml, "fuzz.riskspace.yaml", options);
  });
  return 0;
}
