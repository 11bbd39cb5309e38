#include "ros_harness.hpp"

#include <arpa/inet.h>
#include <diagnostic_msgs/DiagnosticArray.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <thread>

namespace rave::test {

namespace {

int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  address.sin_port = 0;
  socklen_t length = sizeof address;
  if (fd < 0 || ::bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
    throw std::runtime_error("no free TCP port on the loopback");
  }
  ::close(fd);
  return ntohs(address.sin_port);
}

}  // namespace

ChildProcess::ChildProcess(const std::vector<std::string>& argv, const std::string& log_file) {
  pid_ = ::fork();
  if (pid_ < 0) throw std::runtime_error("fork failed");
  if (pid_ == 0) {
    const int log = ::open(log_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (log >= 0) {
      ::dup2(log, 1);
      ::dup2(log, 2);
    }
    std::vector<char*> args;
    for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execvp(args[0], args.data());
    ::_exit(127);
  }
}

bool ChildProcess::running() {
  if (pid_ <= 0) return false;
  int status = 0;
  if (::waitpid(pid_, &status, WNOHANG) == pid_) {
    pid_ = -1;
    return false;
  }
  return true;
}

void ChildProcess::stop() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGINT);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  int status = 0;
  while (::waitpid(pid_, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  pid_ = -1;
}

RosWorld::RosWorld(const std::string& name) {
  if (ros::isInitialized()) {
    throw std::logic_error(
        "one RosWorld per process (roscpp keeps its first master): run one test per process, as "
        "ctest does");
  }
  const int port = free_port();
  master_uri_ = "http://127.0.0.1:" + std::to_string(port) + "/";
  ::setenv("ROS_MASTER_URI", master_uri_.c_str(), 1);
  ::setenv("ROS_IP", "127.0.0.1", 1);
  ::unsetenv("ROS_HOSTNAME");
  const std::string log = "/tmp/rave_ros_test_" + std::to_string(::getpid()) + "_master.log";
  children_.push_back(std::make_unique<ChildProcess>(
      std::vector<std::string>{"rosmaster", "--core", "-p", std::to_string(port)}, log));
  int argc = 0;
  ros::init(argc, nullptr, name,
            ros::init_options::NoSigintHandler | ros::init_options::AnonymousName);
  const bool up = spin_until([] { return ros::master::check(); }, std::chrono::seconds(20));
  if (!up)
    throw std::runtime_error("rosmaster did not come up on " + master_uri_ + " (log " + log + ")");
  ros::start();
}

RosWorld::~RosWorld() {
  // The node first (it talks to the master while it shuts down), then the master.
  for (auto it = children_.rbegin(); it != children_.rend(); ++it) (*it)->stop();
  ros::shutdown();
}

ChildProcess& RosWorld::start_node(const std::map<std::string, std::string>& params,
                                   const std::vector<std::string>& remaps) {
  for (const auto& [key, yaml] : params) {
    XmlRpc::XmlRpcValue value;
    // Numbers and lists as YAML would read them; everything else a string.
    if (yaml == "true" || yaml == "false") {
      value = yaml == "true";
    } else if (!yaml.empty() && yaml.front() == '[') {
      value.setSize(0);
      std::string body = yaml.substr(1, yaml.size() - 2);
      std::size_t at = 0;
      int k = 0;
      while (at < body.size()) {
        const std::size_t comma = body.find(',', at);
        value[k++] = std::stod(body.substr(at, comma - at));
        at = comma == std::string::npos ? body.size() : comma + 1;
      }
    } else {
      char* end = nullptr;
      const long integer = std::strtol(yaml.c_str(), &end, 10);
      if (!yaml.empty() && *end == '\0') {
        value = static_cast<int>(integer);
      } else {
        const double real = std::strtod(yaml.c_str(), &end);
        if (!yaml.empty() && *end == '\0')
          value = real;
        else
          value = yaml;
      }
    }
    ros::param::set("/rave/" + key, value);
  }
  std::vector<std::string> argv = {RAVE_ROS_NODE, "__name:=rave"};
  argv.insert(argv.end(), remaps.begin(), remaps.end());
  const std::string log = "/tmp/rave_ros_test_" + std::to_string(::getpid()) + "_node.log";
  children_.push_back(std::make_unique<ChildProcess>(argv, log));
  return *children_.back();
}

bool spin_until(const std::function<bool()>& done, std::chrono::duration<double> timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    if (ros::isStarted()) ros::spinOnce();
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  return true;
}

namespace {

double value_in(const std::map<std::string, std::string>& report, const std::string& key) {
  const auto it = report.find(key);
  return it == report.end() ? -1.0 : std::stod(it->second);
}

}  // namespace

DiagnosticsProbe::DiagnosticsProbe(ros::NodeHandle& node) {
  sub_ = node.subscribe<diagnostic_msgs::DiagnosticArray>(
      "/diagnostics", 10, [this](const diagnostic_msgs::DiagnosticArray::ConstPtr& array) {
        for (const auto& status : array->status) {
          if (status.name.find("estimator") == std::string::npos) continue;
          std::map<std::string, std::string> report;
          for (const auto& kv : status.values) report[kv.key] = kv.value;
          std::lock_guard<std::mutex> lock(mutex_);
          message_ = status.message;
          reports_.push_back(std::move(report));
        }
      });
}

double DiagnosticsProbe::value(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reports_.empty() ? -1.0 : value_in(reports_.back(), key);
}

std::string DiagnosticsProbe::summary() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return message_;
}

std::size_t DiagnosticsProbe::reports() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return reports_.size();
}

std::vector<double> DiagnosticsProbe::history(const std::string& key) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::vector<double> values;
  values.reserve(reports_.size());
  for (const auto& report : reports_) values.push_back(value_in(report, key));
  return values;
}

}  // namespace rave::test
