// publishing_regulator node: /joint_speed_temp -> /joint_speed at 125 Hz (thin ROS wrapper around
// RegulatorPolicy).
//
// Subscribes  joint_speed_temp  trajectory_msgs/JointTrajectory  (from the arm control nodes)
// Publishes   joint_speed       trajectory_msgs/JointTrajectory  (to the UR driver)
// Parameters (private, see config/regulator.yaml):
//   ~period             double  s       0.008  repeat period when nothing new arrives
//   ~stale_timeout      double  s       0.1    input age after which zero velocities are sent
//   ~stop_acceleration  double  rad/s^2 10.0   acceleration sent with the zero command
//   ~sched_fifo_priority int    -       0      >0: run the timing thread SCHED_FIFO at this priority
//   ~overrun_report_period double s     10.0   how often missed-deadline counts are logged
//
// New input is forwarded at once from the subscriber callback; a timing thread sleeps until the
// absolute deadline (last publish + period on a steady clock) and repeats or zeroes.
#include <pthread.h>
#include <sched.h>
#include <sys/prctl.h>

#include <chrono>
#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include <ros/ros.h>
#include <trajectory_msgs/JointTrajectory.h>

#include "publishing_regulator/regulator_policy.h"

namespace publishing_regulator {
namespace {

using Clock = std::chrono::steady_clock;
using Trajectory = trajectory_msgs::JointTrajectory;

double toSeconds(Clock::time_point t) {
  return std::chrono::duration<double>(t.time_since_epoch()).count();
}

Clock::time_point fromSeconds(double s) {
  return Clock::time_point(std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)));
}

// Reads a private double parameter; a value of the wrong type is an error naming the parameter.
bool readParam(const ros::NodeHandle& pnh, const std::string& name, double& value) {
  if (!pnh.hasParam(name)) return true;  // keep the default
  if (pnh.getParam(name, value)) return true;
  ROS_FATAL("parameter ~%s must be a number (see config/regulator.yaml)", name.c_str());
  return false;
}

class RegulatorNode {
 public:
  RegulatorNode(ros::NodeHandle& nh, const RegulatorConfig& config, double report_period)
      : config_(config), policy_(config), report_period_(report_period) {
    pub_ = nh.advertise<Trajectory>("joint_speed", 10);
    sub_ = nh.subscribe("joint_speed_temp", 10, &RegulatorNode::onInput, this, ros::TransportHints().tcpNoDelay());
  }

  void onInput(const Trajectory::ConstPtr& msg) {
    std::lock_guard<std::mutex> lock(mutex_);
    policy_.onInput(toSeconds(Clock::now()));
    last_ = msg;
    if (was_stale_) {
      ROS_INFO("fresh input on joint_speed_temp: forwarding again");
      was_stale_ = false;
    }
    pub_.publish(msg);
    wake_.notify_one();  // the deadline moved: re-arm the timing thread
  }

  // Timing thread: sleep until the absolute deadline, then repeat or publish zeros.
  void run() {
    double next_report = toSeconds(Clock::now()) + report_period_;
    std::unique_lock<std::mutex> lock(mutex_);
    while (ros::ok()) {
      const double deadline = policy_.nextDeadline();
      if (std::isinf(deadline)) {
        wake_.wait_for(lock, std::chrono::milliseconds(100));
      } else {
        wake_.wait_until(lock, fromSeconds(deadline));
      }
      const double now = toSeconds(Clock::now());
      switch (policy_.onDeadline(now)) {
        case Action::kRepeat: pub_.publish(last_); break;
        case Action::kZero: publishZero(); break;
        default: break;
      }
      if (now >= next_report) {
        if (policy_.missedDeadlines() > 0) {
          ROS_WARN("missed %lu deadlines in the last %.0f s (worst wake-up lateness %.2f ms)",
                   static_cast<unsigned long>(policy_.missedDeadlines()), report_period_, policy_.maxLateness() * 1e3);
        }
        policy_.resetStatistics();
        next_report = now + report_period_;
      }
    }
  }

 private:
  void publishZero() {
    if (!was_stale_) {
      ROS_WARN("joint_speed_temp is older than %.3f s: publishing zero velocities", config_.stale_timeout);
      was_stale_ = true;
      zero_ = boost::make_shared<Trajectory>(*last_);
      zero_->points.resize(1);
      auto& p = zero_->points[0];
      p.velocities.assign(6, 0.0);
      p.accelerations.assign(6, config_.stop_acceleration);
      p.effort.clear();
      // stamp + time_from_start is a command's time (the control nodes' convention): a zero's
      // command time is when it is sent
      p.time_from_start = ros::Duration(0.0);
    }
    zero_->header.stamp = ros::Time::now();
    pub_.publish(zero_);
  }

  RegulatorConfig config_;
  RegulatorPolicy policy_;
  double report_period_;
  ros::Publisher pub_;
  ros::Subscriber sub_;
  std::mutex mutex_;
  std::condition_variable wake_;
  Trajectory::ConstPtr last_;
  boost::shared_ptr<Trajectory> zero_;
  bool was_stale_ = false;
};

}  // namespace
}  // namespace publishing_regulator

int main(int argc, char** argv) {
  using namespace publishing_regulator;
  ros::init(argc, argv, "publishing_regulator");
  ros::NodeHandle nh, pnh("~");

  RegulatorConfig config;
  double report_period = 10.0;
  int fifo_priority = 0;
  if (!readParam(pnh, "period", config.period) || !readParam(pnh, "stale_timeout", config.stale_timeout) ||
      !readParam(pnh, "stop_acceleration", config.stop_acceleration) ||
      !readParam(pnh, "overrun_report_period", report_period)) {
    return 1;
  }
  if (pnh.hasParam("sched_fifo_priority") && !pnh.getParam("sched_fifo_priority", fifo_priority)) {
    ROS_FATAL("parameter ~sched_fifo_priority must be an integer");
    return 1;
  }
  const std::string error = validate(config);
  if (!error.empty() || report_period <= 0.0) {
    ROS_FATAL("invalid parameter: %s", error.empty() ? "~overrun_report_period must be > 0 s" : error.c_str());
    return 1;
  }

  RegulatorNode node(nh, config, report_period);
  ros::AsyncSpinner spinner(1);  // subscriber callbacks forward input at once
  spinner.start();

  // Timer slack defaults to 50 us on Linux; the regulator wants its wake-ups on time.
  prctl(PR_SET_TIMERSLACK, 1UL, 0, 0, 0);
  if (fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = fifo_priority;
    if (pthread_setschedparam(pthread_self(), SCHED_FIFO, &sp) != 0) {
      ROS_WARN("could not switch to SCHED_FIFO priority %d (needs CAP_SYS_NICE); running SCHED_OTHER", fifo_priority);
    }
  }
  ROS_INFO("publishing_regulator: period %.4f s, stale_timeout %.3f s, stop_acceleration %.2f rad/s^2", config.period,
           config.stale_timeout, config.stop_acceleration);
  node.run();
  spinner.stop();
  return 0;
}
