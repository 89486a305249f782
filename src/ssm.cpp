#include "riskspace/ssm.hpp"

#include <algorithm>
#include <cmath>

#include "riskspace/errors.hpp"
#include "riskspace/format.hpp"

namespace riskspace {

void checkSsmParams(const SsmParams& p, const Model& model, const std::string& src) {
  auto nonNegative = [&](double v, const char* field, const char* unit) {
    if (!(v >= 0) || !std::isfinite(v))
      throw InputError(src, 0, std::string("ssm.") + field, formatNumber(v), std::string("must be non-negative and finite [") + unit + "]");
  };
  nonNegative(p.reaction_time, "reaction_time", "s");
  nonNegative(p.intrusion, "intrusion", "m");
  nonNegative(p.sensor_uncertainty, "sensor_uncertainty", "m");
  nonNegative(p.robot_uncertainty, "robot_uncertainty", "m");
  if (!std::isnan(p.deceleration) && (!(p.deceleration > 0) || !std::isfinite(p.deceleration)))
    throw InputError(src, 0, "ssm.deceleration", formatNumber(p.deceleration), "must be positive and finite [m/s²], or limits");
  if (!std::isnan(p.human_speed)) nonNegative(p.human_speed, "human_speed", "m/s");
  nonNegative(p.standstill_speed, "standstill_speed", "rad/s");
  if (!(p.resume_rate > 0) || !std::isfinite(p.resume_rate))
    throw InputError(src, 0, "ssm.resume_rate", formatNumber(p.resume_rate), "must be positive and finite [1/s]");
  if (p.decelerationFromLimits()) {
    bool any = false;
    for (int j = 0; j < model.dof(); ++j) any |= std::isfinite(model.accelerationLimits()[j]) && model.accelerationLimits()[j] > 0;
    if (!any)
      throw InputError(src, 0, "ssm.deceleration", "limits",
                       "the robot " + model.name() + " has no joint acceleration limits: give a deceleration [m/s²]");
  }
}

SsmTerms ssmSeparation(const SsmParams& p, double v_h, double v_r, double stop_time) noexcept {
  v_h = std::max(0.0, v_h);
  v_r = std::max(0.0, v_r);
  SsmTerms t;
  t.s_h = v_h * (p.reaction_time + stop_time);
  t.s_r = v_r * p.reaction_time;
  t.s_s = 0.5 * v_r * stop_time;
  t.separation = t.s_h + t.s_r + t.s_s + p.fixedTerms();
  return t;
}

double ssmStopTime(const SsmParams& p, const Model& model, const Eigen::Ref<const Eigen::VectorXd>& qd, double v_r) noexcept {
  if (!p.decelerationFromLimits()) return std::max(0.0, v_r) / p.deceleration;
  double ts = 0;
  const Eigen::VectorXd& a = model.accelerationLimits();
  for (Eigen::Index j = 0; j < qd.size(); ++j)
    if (std::isfinite(a[j]) && a[j] > 0) ts = std::max(ts, std::abs(qd[j]) / a[j]);
  return ts;
}

double ssmAllowedSpeed(const SsmParams& p, double distance, double v_h, double a) noexcept {
  v_h = std::max(0.0, v_h);
  const double b = a * p.reaction_time + v_h;
  const double arg = a * a * p.reaction_time * p.reaction_time + v_h * v_h + 2.0 * a * (distance - p.fixedTerms());
  if (!(arg >= 0)) return -b;
  return -b + std::sqrt(arg);
}

}  // namespace riskspace
