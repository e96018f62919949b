// Timing policy of the publishing regulator, free of ROS so it can be unit-tested.
//
// The paper's regulator forwards each new /joint_speed_temp message as /joint_speed at once and,
// when nothing new arrives within one period (8 ms), publishes the previous message again, so the
// UR driver sees a command every 8 ms. This project adds an input-age gate: once the newest input is
// older than stale_timeout, the regulator publishes zero velocities instead, and keeps doing so until
// fresh input arrives. Times are seconds on a monotonic clock chosen by the caller.
#pragma once

#include <cstdint>
#include <string>

namespace publishing_regulator {

struct RegulatorConfig {
  double period = 0.008;            // s, repeat period (125 Hz)
  double stale_timeout = 0.1;       // s, input age after which zeros are published
  double stop_acceleration = 10.0;  // rad/s^2, acceleration sent with the zero command
};

// Returns an empty string if the config is valid, else a message naming the bad parameter.
std::string validate(const RegulatorConfig& config);

enum class Action {
  kNothing,  // nothing to publish (no input has ever arrived)
  kForward,  // publish the new input now
  kRepeat,   // publish the last input again
  kZero,     // publish zero velocities (input stale)
};

class RegulatorPolicy {
 public:
  explicit RegulatorPolicy(const RegulatorConfig& config);

  // A new input arrived at time now: it is forwarded at once and the next deadline moves to
  // now + period (the regulator only repeats when nothing new came).
  Action onInput(double now);

  // The caller woke at time now >= nextDeadline(). Returns what to publish and advances the
  // deadline by whole periods on the absolute grid; deadlines already passed by more than one
  // period are counted as missed (overruns) rather than published in a burst.
  // Input found stale on a wake-up that came a period or more late is repeated once more instead
  // of zeroed: the regulator did not run either (VM freeze, CPU starvation), so the producer may
  // have been held up with it and publish right after; the verdict waits one period (once until
  // the next input), so a dead producer is still stopped at most one period later.
  Action onDeadline(double now);

  // Absolute time of the next deadline; +infinity until the first input arrives.
  double nextDeadline() const { return next_deadline_; }

  bool stale(double now) const;
  std::uint64_t missedDeadlines() const { return missed_; }
  double maxLateness() const { return max_lateness_; }  // s, worst wake-up lateness seen
  void resetStatistics();

 private:
  RegulatorConfig config_;
  bool have_input_ = false;
  double last_input_time_ = 0.0;
  double next_deadline_;
  bool grace_used_ = false;  // the current stale episode is decided (zeros sent or grace given)
  std::uint64_t missed_ = 0;
  double max_lateness_ = 0.0;
};

}  // namespace publishing_regulator
