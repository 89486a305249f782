// Numbers as users read them, in error messages, summaries and tables: one home for every such text, so
// that a value reads the same everywhere (never std::to_string(double), which prints 1e-9 as 0.000000).
#pragma once

#include <Eigen/Core>
#include <string>

namespace riskspace {

/// The shortest decimal text that reads back as exactly `v` ("0.001", "1e-09", "250", "inf", "-inf",
/// "nan"): for values a user wrote, quoted back in errors, and for files that must read back exactly.
std::string formatNumber(double v);
/// `v` to `significant` significant digits (printf's %g: "0.08249", "1.2e-05"), inf and nan spelled out:
/// for measured values in summaries and tables.
std::string formatSignificant(double v, int significant = 4);
/// `v` with `decimals` digits after the point (printf's %f), inf and nan spelled out.
std::string formatFixed(double v, int decimals);
/// "(x, y, z)", each with formatFixed.
std::string formatVector(const Eigen::Vector3d& v, int decimals = 4);

}  // namespace riskspace
