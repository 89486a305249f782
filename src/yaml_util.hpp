// Private helpers for reading YAML with errors that name the file, line, field and value.
#pragma once

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <initializer_list>
#include <string>
#include <vector>

namespace riskspace::detail {

/// The largest magnitude a number in a YAML input may have.
inline constexpr double kMaxMagnitude = 1e9;

/// A YAML node together with the file it came from and the dotted path of the field it is, so that
/// every error can say where it is.
class YamlField {
 public:
  YamlField(std::string source, YAML::Node node, std::string path)
      : source_(std::move(source)), node_(std::move(node)), path_(std::move(path)) {}

  /// Parses a document; a syntax error is an InputError with the line.
  static YamlField parse(const std::string& text, const std::string& source);

  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }
  const YAML::Node& node() const { return node_; }
  int line() const;  ///< 1-based; 0 when unknown

  bool isMap() const { return node_.IsMap(); }
  bool isSequence() const { return node_.IsSequence(); }
  bool isScalar() const { return node_.IsScalar(); }
  bool has(const std::string& key) const;
  YamlField operator[](const std::string& key) const;  ///< fails when the key is missing
  YamlField at(size_t index) const;
  size_t size() const;
  std::vector<std::string> keys() const;  ///< in document order

  /// Fails on the first key not in `known`, suggesting the closest known key.
  void checkKeys(std::initializer_list<const char*> known) const;
  void requireMap() const;
  void requireSequence() const;

  std::string asString() const;
  /// A number; also accepts angle expressions such as "pi", "-pi/2", "2*pi", "0.5 pi".
  double asDouble() const;
  int asInt() const;
  bool asBool() const;
  Eigen::Vector3d asVector3() const;
  std::vector<double> asDoubles() const;

  [[noreturn]] void fail(const std::string& problem) const;
  [[noreturn]] void failValue(const std::string& value, const std::string& problem) const;

 private:
  std::string source_;
  YAML::Node node_;
  std::string path_;
};

/// The candidate closest to `word` by edit distance, or "" when none is reasonably close.
std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates);

/// Parses a number or an angle expression ("pi/2", "-2*pi", "1.5"); false when it is neither.
bool parseNumberExpression(const std::string& text, double* value);

/// x y z translation and URDF roll-pitch-yaw (R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Isometry3d poseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy);

}  // namespace riskspace::detail
