#include "riskspace/robots.hpp"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "embedded_files.hpp"
#include "riskspace/dh.hpp"
#include "riskspace/errors.hpp"
#include "riskspace/urdf.hpp"

namespace riskspace {
namespace {

struct Builtin {
  const char* name;
  const char* file;     // URDF or DH YAML
  const char* sidecar;  // or nullptr
};

constexpr Builtin kBuiltins[] = {
    {"ur5e", "ur5e.urdf", "ur5e.riskspace.yaml"},
    {"panda", "panda.urdf", "panda.riskspace.yaml"},
    {"ur5e_dh", "ur5e_dh.yaml", nullptr},
    {"panda_dh", "panda_dh.yaml", nullptr},
};

const std::map<std::string, std::string>& embedded() {
  static const std::map<std::string, std::string> files = [] {
    std::map<std::string, std::string> m;
    for (const detail::EmbeddedFile* f = detail::kEmbeddedFiles; f->name; ++f) m.emplace(f->name, f->text);
    return m;
  }();
  return files;
}

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

}  // namespace

std::vector<std::string> builtinRobotNames() {
  std::vector<std::string> names;
  for (const auto& b : kBuiltins) names.emplace_back(b.name);
  return names;
}

const std::string& builtinRobotFile(const std::string& file_name) {
  const auto& files = embedded();
  auto it = files.find(file_name);
  if (it == files.end()) throw InputError("builtin", 0, "file", file_name, "no built-in data file with this name");
  return it->second;
}

Model loadBuiltinRobot(const std::string& name) {
  for (const auto& b : kBuiltins) {
    if (name != b.name) continue;
    const std::string source = std::string("builtin:") + b.name + " (data/robots/" + b.file + ")";
    const std::string& text = builtinRobotFile(b.file);
    if (endsWith(b.file, ".urdf")) {
      if (b.sidecar)
        return loadUrdfString(text, source, builtinRobotFile(b.sidecar), std::string("builtin:data/robots/") + b.sidecar);
      return loadUrdfString(text, source);
    }
    return loadDhYamlString(text, source);
  }
  std::string names;
  for (const auto& b : kBuiltins) names += std::string(names.empty() ? "" : ", ") + b.name;
  throw InputError("builtin", 0, "robot", name, "unknown built-in robot (built-ins: " + names + ")");
}

Model loadRobot(const std::string& name_or_path, const UrdfOptions& options) {
  for (const auto& b : kBuiltins) {
    if (name_or_path != b.name || !endsWith(b.file, ".urdf")) continue;
    const std::string source = std::string("builtin:") + b.name + " (data/robots/" + b.file + ")";
    std::optional<std::string> sidecar;
    std::string sidecar_source;
    if (!options.sidecar_path.empty()) {
      sidecar = readInputFile(options.sidecar_path, "sidecar", kMaxDescriptionBytes);
      sidecar_source = options.sidecar_path;
    } else if (b.sidecar && options.use_sidecar) {
      sidecar = builtinRobotFile(b.sidecar);
      sidecar_source = std::string("builtin:data/robots/") + b.sidecar;
    }
    UrdfOptions o = options;
    if (o.urdf_dir.empty()) o.urdf_dir = ".";
    return loadUrdfString(builtinRobotFile(b.file), source, sidecar, sidecar_source, o);
  }
  std::string lower = name_or_path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (endsWith(lower, ".urdf") || endsWith(lower, ".xml")) {
    if (!std::filesystem::exists(name_or_path)) return loadRobot(name_or_path);  // its error
    return loadUrdf(name_or_path, options);
  }
  return loadRobot(name_or_path);
}

Model loadRobot(const std::string& name_or_path) {
  for (const auto& b : kBuiltins)
    if (name_or_path == b.name) return loadBuiltinRobot(name_or_path);
  if (!std::filesystem::exists(name_or_path)) {
    std::string names;
    for (const auto& b : kBuiltins) names += std::string(names.empty() ? "" : ", ") + b.name;
    throw InputError(name_or_path, 0, "robot", name_or_path,
                     "neither a built-in robot (" + names + ") nor an existing file");
  }
  std::string lower = name_or_path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (endsWith(lower, ".urdf") || endsWith(lower, ".xml")) return loadUrdf(name_or_path);
  if (endsWith(lower, ".yaml") || endsWith(lower, ".yml")) return loadDhYaml(name_or_path);
  throw InputError(name_or_path, 0, "robot", name_or_path,
                   "unknown robot file type (expected .urdf or .xml for URDF, .yaml or .yml for a DH table)");
}

LoadedRobot loadRobotWithUrdf(const std::string& name_or_path) {
  for (const auto& b : kBuiltins)
    if (name_or_path == b.name) {
      LoadedRobot r{loadBuiltinRobot(name_or_path), "", ""};
      if (endsWith(b.file, ".urdf")) {
        r.urdf_text = builtinRobotFile(b.file);
        r.urdf_source = std::string("builtin:data/robots/") + b.file;
      }
      return r;
    }
  LoadedRobot r{loadRobot(name_or_path), "", ""};
  std::string lower = name_or_path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (endsWith(lower, ".urdf") || endsWith(lower, ".xml")) {
    r.urdf_text = readInputFile(name_or_path, "urdf", kMaxDescriptionBytes);
    r.urdf_source = name_or_path;
  }
  return r;
}

LoadedRobot loadRobotWithSidecar(const std::string& name_or_path, const std::string& sidecar_path) {
  const std::string sidecar = readInputFile(sidecar_path, "sidecar", kMaxDescriptionBytes);
  for (const auto& b : kBuiltins)
    if (name_or_path == b.name) {
      if (!endsWith(b.file, ".urdf"))
        throw InputError(sidecar_path, 0, "sidecar", name_or_path, "a DH table has no sidecar (its options are in the table)");
      const std::string source = std::string("builtin:") + b.name + " (data/robots/" + b.file + ")";
      LoadedRobot r{loadUrdfString(builtinRobotFile(b.file), source, sidecar, sidecar_path), builtinRobotFile(b.file),
                    std::string("builtin:data/robots/") + b.file};
      return r;
    }
  std::string lower = name_or_path;
  std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
  if (!(endsWith(lower, ".urdf") || endsWith(lower, ".xml")))
    throw InputError(sidecar_path, 0, "sidecar", name_or_path, "only a URDF robot takes a sidecar");
  UrdfOptions o;
  o.sidecar_path = sidecar_path;
  LoadedRobot r{loadUrdf(name_or_path, o), "", name_or_path};
  r.urdf_text = readInputFile(name_or_path, "urdf", kMaxDescriptionBytes);
  return r;
}

}  // namespace riskspace
