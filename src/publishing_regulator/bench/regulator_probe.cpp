// Benchmark probe (not a test): subscribes /joint_speed for ~duration seconds and writes the
// steady-clock arrival time of every message (one per line, seconds) to ~output. Written in C++ so
// the measuring side adds as little jitter as possible. Used by bench/bench_regulator.py.
#include <chrono>
#include <fstream>
#include <vector>

#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <trajectory_msgs/JointTrajectory.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "regulator_probe");
  ros::NodeHandle nh, pnh("~");
  double duration = 30.0;
  std::string output = "/tmp/regulator_probe.txt";
  pnh.param("duration", duration, duration);
  pnh.param("output", output, output);
  std::vector<double> stamps;
  stamps.reserve(static_cast<size_t>(duration * 200));
  auto sub = nh.subscribe<trajectory_msgs::JointTrajectory>(
      "joint_speed", 100,
      [&stamps](const trajectory_msgs::JointTrajectory::ConstPtr&) {
        stamps.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count());
      },
      ros::VoidConstPtr(), ros::TransportHints().tcpNoDelay());
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(duration);
  // callAvailable waits on the queue's condition variable: event-driven, no polling delay.
  while (ros::ok() && std::chrono::steady_clock::now() < end) {
    ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));
  }
  std::ofstream out(output);
  out.precision(9);
  for (double s : stamps) out << std::fixed << s << "\n";
  return 0;
}
