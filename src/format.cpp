#include "riskspace/format.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace riskspace {
namespace {

const char* nonFinite(double v) { return std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf"); }

}  // namespace

std::string formatNumber(double v) {
  if (!std::isfinite(v)) return nonFinite(v);
  char buf[64];
  const auto [ptr, ec] = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  return ec == std::errc() ? std::string(buf, ptr) : std::string("nan");
}

std::string formatSignificant(double v, int significant) {
  if (!std::isfinite(v)) return nonFinite(v);
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", significant < 1 ? 1 : (significant > 17 ? 17 : significant), v);
  return buf;
}

std::string formatFixed(double v, int decimals) {
  if (!std::isfinite(v)) return nonFinite(v);
  char buf[400];  // %f of 1e308 has 309 digits
  std::snprintf(buf, sizeof buf, "%.*f", decimals < 0 ? 0 : (decimals > 17 ? 17 : decimals), v);
  return buf;
}

std::string formatVector(const Eigen::Vector3d& v, int decimals) {
  return "(" + formatFixed(v.x(), decimals) + ", " + formatFixed(v.y(), decimals) + ", " + formatFixed(v.z(), decimals) + ")";
}

}  // namespace riskspace
