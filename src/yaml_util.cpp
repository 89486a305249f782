#include "yaml_util.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include "riskspace/errors.hpp"

namespace riskspace::detail {

namespace {

std::string scalarText(const YAML::Node& n) {
  if (n.IsScalar()) return n.Scalar();
  if (n.IsSequence()) return "[sequence]";
  if (n.IsMap()) return "{map}";
  return "";
}

size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (size_t j = 1; j <= b.size(); ++j) {
      const size_t sub = prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1);
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, sub});
    }
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

}  // namespace

YamlField YamlField::parse(const std::string& text, const std::string& source) {
  requireUtf8Text(text, source);
  try {
    return YamlField(source, YAML::Load(text), "");
  } catch (const YAML::Exception& e) {
    throw InputError(source, e.mark.line >= 0 ? e.mark.line + 1 : 0, "YAML", "", "malformed YAML: " + e.msg);
  }
}

int YamlField::line() const {
  const YAML::Mark m = node_.Mark();
  return m.line >= 0 ? m.line + 1 : 0;
}

bool YamlField::has(const std::string& key) const { return node_.IsMap() && node_[key]; }

YamlField YamlField::operator[](const std::string& key) const {
  requireMap();
  const std::string child_path = path_.empty() ? key : path_ + "." + key;
  YAML::Node child = node_[key];
  if (!child) throw InputError(source_, line(), child_path, "", "required field is missing");
  return YamlField(source_, child, child_path);
}

YamlField YamlField::at(size_t index) const {
  requireSequence();
  return YamlField(source_, node_[index], path_ + "[" + std::to_string(index) + "]");
}

size_t YamlField::size() const { return node_.size(); }

std::vector<std::string> YamlField::keys() const {
  requireMap();
  std::vector<std::string> out;
  for (const auto& kv : node_) out.push_back(kv.first.as<std::string>());
  return out;
}

void YamlField::checkKeys(std::initializer_list<const char*> known) const {
  requireMap();
  std::vector<std::string> names(known.begin(), known.end());
  std::vector<std::pair<std::string, int>> seen;  // each key and its line: a key given twice is an error
  for (const auto& kv : node_) {
    const YAML::Mark m = kv.first.Mark();
    const int at = m.line >= 0 ? m.line + 1 : line();
    if (!kv.first.IsScalar())
      throw InputError(source_, at, path_.empty() ? "(key)" : path_, "", "a key must be a plain name, not a list or a map");
    const std::string key = kv.first.as<std::string>();
    for (const auto& [k, l] : seen)
      if (k == key)
        throw InputError(source_, at, path_.empty() ? key : path_ + "." + key, key,
                         "key given twice (first at line " + std::to_string(l) + "); give it once");
    seen.emplace_back(key, at);
    if (std::find(names.begin(), names.end(), key) != names.end()) continue;
    const std::string suggestion = closestMatch(key, names);
    std::string problem = "unknown key";
    if (!suggestion.empty()) problem += "; did you mean '" + suggestion + "'?";
    else {
      problem += "; valid keys:";
      for (const auto& n : names) problem += " " + n;
    }
    throw InputError(source_, at, path_.empty() ? key : path_ + "." + key, key, problem);
  }
}

void YamlField::requireMap() const {
  if (!node_.IsMap()) fail("expected a map (key: value pairs)");
}

void YamlField::requireSequence() const {
  if (!node_.IsSequence()) fail("expected a list");
}

std::string YamlField::asString() const {
  if (!node_.IsScalar()) fail("expected a string");
  if (!isValidUtf8(node_.Scalar())) failValue(node_.Scalar(), "not valid UTF-8 text");
  return node_.Scalar();
}

double YamlField::asDouble() const {
  if (!node_.IsScalar()) fail("expected a number");
  double v = 0;
  if (!parseNumberExpression(node_.Scalar(), &v)) failValue(node_.Scalar(), "not a number");
  if (!std::isfinite(v)) failValue(node_.Scalar(), "not a finite number");
  // No quantity riskspace reads comes near this (docs/reliability.md); beyond it, products of such values
  // overflow to infinity inside the computation.
  if (std::abs(v) > kMaxMagnitude) failValue(node_.Scalar(), "a magnitude above 1e9: no riskspace setting takes such a value");
  return v;
}

int YamlField::asInt() const {
  const double v = asDouble();
  if (v != std::floor(v) || std::abs(v) > 2e9) failValue(node_.Scalar(), "expected an integer");
  return static_cast<int>(v);
}

bool YamlField::asBool() const {
  if (!node_.IsScalar()) fail("expected true or false");
  const std::string& s = node_.Scalar();
  if (s == "true" || s == "True" || s == "yes" || s == "on") return true;
  if (s == "false" || s == "False" || s == "no" || s == "off") return false;
  failValue(s, "expected true or false");
}

Eigen::Vector3d YamlField::asVector3() const {
  if (!node_.IsSequence() || node_.size() != 3) fail("expected a list of 3 numbers [x, y, z]");
  return Eigen::Vector3d(at(0).asDouble(), at(1).asDouble(), at(2).asDouble());
}

std::vector<double> YamlField::asDoubles() const {
  requireSequence();
  std::vector<double> out;
  for (size_t i = 0; i < node_.size(); ++i) out.push_back(at(i).asDouble());
  return out;
}

void YamlField::fail(const std::string& problem) const {
  throw InputError(source_, line(), path_.empty() ? "(document)" : path_, scalarText(node_), problem);
}

void YamlField::failValue(const std::string& value, const std::string& problem) const {
  throw InputError(source_, line(), path_.empty() ? "(document)" : path_, value, problem);
}

std::string closestMatch(const std::string& word, const std::vector<std::string>& candidates) {
  std::string best;
  size_t best_d = std::string::npos;
  for (const auto& c : candidates) {
    const size_t d = editDistance(word, c);
    if (d < best_d) {
      best_d = d;
      best = c;
    }
  }
  // Close enough to be a typo: at most a third of the word's letters wrong (and at least one allowed).
  const size_t allowed = std::max<size_t>(2, word.size() / 3);
  return best_d <= allowed ? best : std::string();
}

bool parseNumberExpression(const std::string& text, double* value) {
  std::string s;
  for (char c : text)
    if (!std::isspace(static_cast<unsigned char>(c))) s += c;
  if (s.empty()) return false;
  // YAML's special floats.
  if (s == ".nan" || s == ".NaN" || s == ".NAN") {
    *value = std::numeric_limits<double>::quiet_NaN();
    return true;
  }
  for (const char* inf : {".inf", ".Inf", ".INF"}) {
    if (s == inf || s == std::string("+") + inf || s == std::string("-") + inf) {
      *value = s[0] == '-' ? -std::numeric_limits<double>::infinity() : std::numeric_limits<double>::infinity();
      return true;
    }
  }
  // Plain number (strict: the whole text).
  {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (end && *end == '\0' && end != s.c_str()) {
      // strtod accepts "nan" and "inf"; report them as such (callers check finiteness).
      *value = v;
      return true;
    }
  }
  // An angle expression: [sign][factor][*]pi[/divisor], parsed by hand (std::regex recurses per
  // character, and a long scalar overflowed the stack; std::stod threw on factors beyond the double range).
  size_t i = 0;
  bool negative = false;
  if (i < s.size() && (s[i] == '+' || s[i] == '-')) negative = s[i++] == '-';
  auto unsignedNumber = [&](double* out) {  // digits[.digits][e[+-]digits], or .digits...
    const size_t start = i;
    while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
    if (i < s.size() && s[i] == '.') {
      ++i;
      while (i < s.size() && std::isdigit(static_cast<unsigned char>(s[i]))) ++i;
    }
    if (i == start || (i == start + 1 && s[start] == '.')) {
      i = start;
      return false;
    }
    if (i < s.size() && (s[i] == 'e' || s[i] == 'E')) {
      size_t j = i + 1;
      if (j < s.size() && (s[j] == '+' || s[j] == '-')) ++j;
      const size_t digits = j;
      while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
      if (j > digits) i = j;
    }
    *out = std::strtod(s.substr(start, i - start).c_str(), nullptr);  // ±HUGE_VAL beyond the range
    return true;
  };
  double v = std::numbers::pi;
  double factor = 1;
  if (unsignedNumber(&factor)) {
    v *= factor;
    if (i < s.size() && s[i] == '*') ++i;
  }
  if (s.compare(i, 2, "pi") != 0) return false;
  i += 2;
  if (i < s.size() && s[i] == '/') {
    ++i;
    double den = 0;
    if (!unsignedNumber(&den) || den == 0) return false;
    v /= den;
  }
  if (i != s.size()) return false;
  if (negative) v = -v;
  *value = v;
  return true;
}

Eigen::Isometry3d poseFromXyzRpy(const Eigen::Vector3d& xyz, const Eigen::Vector3d& rpy) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
                Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
                Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
                   .toRotationMatrix();
  t.translation() = xyz;
  return t;
}

}  // namespace riskspace::detail
