// A real ROS 1 master and rave_ros_node for one test process (tests/ros, bench/ros_latency).
//
// RosWorld starts `rosmaster --core -p PORT` on a free port, points this process at it
// (ROS_MASTER_URI, then ros::init) and starts nodes with that same master; its destructor stops
// every process it started, by pid, and waits for each. roscpp binds a process to one master at
// ros::init, so a process holds one RosWorld: ctest runs each TEST in a process of its own.
#pragma once

#include <ros/ros.h>
#include <sys/types.h>

#include <chrono>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <vector>

namespace rave::test {

// A child process, stopped with SIGINT (then SIGKILL after 5 s) and waited for.
class ChildProcess {
 public:
  ChildProcess(const std::vector<std::string>& argv, const std::string& log_file);
  ~ChildProcess() { stop(); }
  ChildProcess(const ChildProcess&) = delete;
  ChildProcess& operator=(const ChildProcess&) = delete;
  bool running();
  void stop();
  pid_t pid() const { return pid_; }

 private:
  pid_t pid_ = -1;
};

class RosWorld {
 public:
  explicit RosWorld(const std::string& name);
  ~RosWorld();

  // rave_ros_node with private parameters `params` (set on the master first; values in YAML
  // as `rosparam set` takes them) and remappings "from:=to".
  ChildProcess& start_node(const std::map<std::string, std::string>& params,
                           const std::vector<std::string>& remaps = {});
  const std::string& master_uri() const { return master_uri_; }

 private:
  std::string master_uri_;
  std::vector<std::unique_ptr<ChildProcess>> children_;
};

// Spins until `done` or the timeout; false on timeout.
bool spin_until(const std::function<bool()>& done, std::chrono::duration<double> timeout);

// The node's diagnostics status ("rave: estimator"): the latest values, and each report's value
// of a key. Thread-safe: the reports arrive on a spinner thread.
class DiagnosticsProbe {
 public:
  explicit DiagnosticsProbe(ros::NodeHandle& node);
  // The value of `key` in the latest status, or -1 before one arrived.
  double value(const std::string& key) const;
  std::string summary() const;
  // The value of `key` in every report received so far, oldest first (-1 where it is missing).
  std::vector<double> history(const std::string& key) const;
  std::size_t reports() const;  // how many have been received

 private:
  mutable std::mutex mutex_;
  std::vector<std::map<std::string, std::string>> reports_;
  std::string message_;
  ros::Subscriber sub_;  // last: unsubscribed before the members its callback writes go
};

}  // namespace rave::test
