// Implementation of the publishing regulator's ROS-free timing policy (see regulator_policy.h).
#include "publishing_regulator/regulator_policy.h"

#include <cmath>
#include <limits>
#include <sstream>

namespace publishing_regulator {

std::string validate(const RegulatorConfig& c) {
  std::ostringstream err;
  if (!std::isfinite(c.period) || c.period <= 0.0 || c.period > 1.0) {
    err << "~period must be in (0, 1] s, got " << c.period;
  } else if (!std::isfinite(c.stale_timeout) || c.stale_timeout <= c.period) {
    err << "~stale_timeout must be finite and greater than ~period (" << c.period << " s), got " << c.stale_timeout;
  } else if (!std::isfinite(c.stop_acceleration) || c.stop_acceleration <= 0.0) {
    err << "~stop_acceleration must be a positive number of rad/s^2, got " << c.stop_acceleration;
  }
  return err.str();
}

RegulatorPolicy::RegulatorPolicy(const RegulatorConfig& config)
    : config_(config), next_deadline_(std::numeric_limits<double>::infinity()) {}

Action RegulatorPolicy::onInput(double now) {
  have_input_ = true;
  last_input_time_ = now;
  grace_used_ = false;
  next_deadline_ = now + config_.period;
  return Action::kForward;
}

bool RegulatorPolicy::stale(double now) const {
  return have_input_ && now - last_input_time_ >= config_.stale_timeout;
}

Action RegulatorPolicy::onDeadline(double now) {
  if (!have_input_ || now < next_deadline_) return Action::kNothing;
  const double lateness = now - next_deadline_;
  if (lateness > max_lateness_) max_lateness_ = lateness;
  // Stay on the absolute grid; skip (and count) the deadlines we slept through.
  const auto periods_late = static_cast<std::uint64_t>(std::floor(lateness / config_.period));
  missed_ += periods_late;
  next_deadline_ += static_cast<double>(periods_late + 1) * config_.period;
  if (!stale(now)) return Action::kRepeat;
  // Overslept into a stale verdict: a producer frozen with us gets one period to publish. Once
  // zeros went out (or the grace was given) the episode is decided: never back to the old speed.
  const bool grace = periods_late > 0 && !grace_used_;
  grace_used_ = true;
  return grace ? Action::kRepeat : Action::kZero;
}

void RegulatorPolicy::resetStatistics() {
  missed_ = 0;
  max_lateness_ = 0.0;
}

}  // namespace publishing_regulator
