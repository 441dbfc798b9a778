#pragma once
// Runs the real `elbow serve` (ELBOW_BIN) on a free loopback port for a test: starts it with
// --port 0, reads the port from its ready line, and stops it by a signal.
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace elbow::service_test {

class ServerProcess {
 public:
  // args: everything after `elbow serve`, one token each; --port 0 is added.
  explicit ServerProcess(std::vector<std::string> args, const std::string& err_path = "") {
    int out[2];
    if (::pipe(out) != 0) throw std::runtime_error("pipe failed");
    pid_ = ::fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      ::dup2(out[1], 1);
      ::close(out[0]);
      ::close(out[1]);
      if (!err_path.empty()) {
        const int fd = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        ::dup2(fd, 2);
      }
      std::vector<std::string> all = {ELBOW_BIN, "serve", "--port", "0"};
      all.insert(all.end(), args.begin(), args.end());
      std::vector<char*> argv;
      for (auto& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(ELBOW_BIN, argv.data());
      ::_exit(127);
    }
    ::close(out[1]);
    out_ = out[0];
    ready_line_ = read_line(std::chrono::seconds(60));
    const std::string key = "http://127.0.0.1:";
    const auto at = ready_line_.find(key);
    if (at == std::string::npos) throw std::runtime_error("no ready line from elbow serve: '" + ready_line_ + "'");
    port_ = std::stoi(ready_line_.substr(at + key.size()));
  }
  ~ServerProcess() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
    if (out_ >= 0) ::close(out_);
  }
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  const std::string& ready_line() const { return ready_line_; }
  void signal(int sig) const { ::kill(pid_, sig); }

  // Waits for the exit; returns the exit code, or -1 if it did not exit within the limit.
  int wait_exit(std::chrono::milliseconds limit) {
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return -1;
  }

  // Resident set size of the server, kB (/proc/PID/status VmRSS).
  long rss_kB() const {
    std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
    for (std::string line; std::getline(in, line);)
      if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
    return -1;
  }

 private:
  std::string read_line(std::chrono::seconds limit) {
    std::string line;
    const auto end = std::chrono::steady_clock::now() + limit;
    while (std::chrono::steady_clock::now() < end) {
      pollfd p{out_, POLLIN, 0};
      if (::poll(&p, 1, 100) <= 0) continue;
      char c;
      if (::read(out_, &c, 1) != 1) break;
      if (c == '\n') return line;
      line += c;
    }
    return line;
  }

  pid_t pid_ = -1;
  int out_ = -1;
  int port_ = 0;
  bool reaped_ = false;
  std::string ready_line_;
};

}  // namespace elbow::service_test
