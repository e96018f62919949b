// gtest of the ROS-free regulator policy: forwarding, repetition on the absolute grid, the stale
// gate (with its one-period grace after a late wake-up), resume, missed-deadline accounting and
// parameter validation.
#include <gtest/gtest.h>

#include <cmath>

#include "publishing_regulator/regulator_policy.h"

using publishing_regulator::Action;
using publishing_regulator::RegulatorConfig;
using publishing_regulator::RegulatorPolicy;

namespace {
RegulatorConfig config() {
  RegulatorConfig c;
  c.period = 0.008;
  c.stale_timeout = 0.1;
  return c;
}
}  // namespace

TEST(RegulatorPolicy, NothingBeforeFirstInput) {
  RegulatorPolicy p(config());
  EXPECT_TRUE(std::isinf(p.nextDeadline()));
  EXPECT_EQ(p.onDeadline(5.0), Action::kNothing);
}

TEST(RegulatorPolicy, ForwardsAtOnceAndMovesDeadline) {
  RegulatorPolicy p(config());
  EXPECT_EQ(p.onInput(1.0), Action::kForward);
  EXPECT_DOUBLE_EQ(p.nextDeadline(), 1.008);
  EXPECT_EQ(p.onDeadline(1.004), Action::kNothing);  // woke early: nothing to do
  EXPECT_EQ(p.onInput(1.005), Action::kForward);
  EXPECT_DOUBLE_EQ(p.nextDeadline(), 1.013);  // repetition only after a full quiet period
}

TEST(RegulatorPolicy, RepeatsOnAbsoluteGrid) {
  RegulatorPolicy p(config());
  p.onInput(0.0);
  for (int k = 1; k <= 10; ++k) {
    const double wake = p.nextDeadline() + 0.0002;  // wakes slightly late every time
    EXPECT_EQ(p.onDeadline(wake), Action::kRepeat);
    EXPECT_NEAR(p.nextDeadline(), 0.008 * (k + 1), 1e-12) << "lateness must not accumulate";
  }
  EXPECT_EQ(p.missedDeadlines(), 0u);
}

TEST(RegulatorPolicy, CountsMissedDeadlinesWithoutBurst) {
  RegulatorPolicy p(config());
  p.onInput(0.0);
  // Woke 3.5 periods after the first deadline (a machine stall): one publish, three missed.
  EXPECT_EQ(p.onDeadline(0.008 + 0.028), Action::kRepeat);
  EXPECT_EQ(p.missedDeadlines(), 3u);
  EXPECT_NEAR(p.nextDeadline(), 0.040, 1e-12);
  EXPECT_NEAR(p.maxLateness(), 0.028, 1e-12);
  p.resetStatistics();
  EXPECT_EQ(p.missedDeadlines(), 0u);
}

TEST(RegulatorPolicy, StaleInputGivesZerosThenResumes) {
  RegulatorPolicy p(config());
  p.onInput(0.0);
  double t = 0.0;
  Action a = Action::kNothing;
  while (t < 0.099) {
    t = p.nextDeadline();
    a = p.onDeadline(t);
    if (t < 0.1 - 1e-9) EXPECT_EQ(a, Action::kRepeat) << "t=" << t;
  }
  // From the first deadline at or past stale_timeout on: zeros, and zeros stay.
  t = p.nextDeadline();
  EXPECT_EQ(p.onDeadline(t), Action::kZero);
  for (int k = 0; k < 100; ++k) EXPECT_EQ(p.onDeadline(p.nextDeadline()), Action::kZero);
  EXPECT_TRUE(p.stale(p.nextDeadline()));
  // Fresh input: forwarded, then repeated again (not zeros).
  const double resume = p.nextDeadline() + 0.001;
  EXPECT_EQ(p.onInput(resume), Action::kForward);
  EXPECT_FALSE(p.stale(resume));
  EXPECT_EQ(p.onDeadline(p.nextDeadline()), Action::kRepeat);
}

TEST(RegulatorPolicy, LateWakeUpGivesTheProducerOnePeriod) {
  RegulatorPolicy p(config());
  p.onInput(0.0);
  // The whole machine froze for 140 ms: the regulator wakes 17 periods late and finds the input
  // 148 ms old. It repeats once instead of zeroing (the producer was frozen too) ...
  EXPECT_EQ(p.onDeadline(0.148), Action::kRepeat);
  // ... and the producer publishes right after: nothing was ever zeroed.
  EXPECT_EQ(p.onInput(0.150), Action::kForward);
  EXPECT_EQ(p.onDeadline(p.nextDeadline()), Action::kRepeat);
  // A producer that stays silent is zeroed on the next punctual deadline, one period later.
  RegulatorPolicy q(config());
  q.onInput(0.0);
  EXPECT_EQ(q.onDeadline(0.148), Action::kRepeat);
  EXPECT_EQ(q.onDeadline(q.nextDeadline()), Action::kZero);
  // Only one grace per stale episode, even if every wake-up is late.
  EXPECT_EQ(q.onDeadline(q.nextDeadline() + 0.02), Action::kZero);
  // A punctual regulator zeroes at once (a dead producer on a running machine), and a late
  // wake-up once it is zeroing never brings the old speed back.
  RegulatorPolicy r(config());
  r.onInput(0.0);
  while (r.nextDeadline() < 0.1 - 1e-9) r.onDeadline(r.nextDeadline());
  EXPECT_EQ(r.onDeadline(r.nextDeadline()), Action::kZero);
  EXPECT_EQ(r.onDeadline(r.nextDeadline() + 0.05), Action::kZero);
  EXPECT_EQ(r.onDeadline(r.nextDeadline()), Action::kZero);
  // Fresh input ends the episode: the next stale verdict after a late wake-up has its grace again.
  r.onInput(1.0);
  EXPECT_EQ(r.onDeadline(1.2), Action::kRepeat);
  EXPECT_EQ(r.onDeadline(r.nextDeadline()), Action::kZero);
}

TEST(RegulatorConfig, ValidationNamesTheParameter) {
  RegulatorConfig c = config();
  EXPECT_EQ(publishing_regulator::validate(c), "");
  c.period = 0.0;
  EXPECT_NE(publishing_regulator::validate(c).find("~period"), std::string::npos);
  c = config();
  c.period = NAN;
  EXPECT_NE(publishing_regulator::validate(c).find("~period"), std::string::npos);
  c = config();
  c.stale_timeout = 0.004;
  EXPECT_NE(publishing_regulator::validate(c).find("~stale_timeout"), std::string::npos);
  c = config();
  c.stop_acceleration = -1.0;
  EXPECT_NE(publishing_regulator::validate(c).find("~stop_acceleration"), std::string::npos);
}

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
