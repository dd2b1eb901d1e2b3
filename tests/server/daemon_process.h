// hxdemd as a child process for the tests that need the real daemon
// (restart_test.cc, daemon_security_test.cc: one executable).
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include <grpcpp/grpcpp.h>

#include "hxdem/v1/service.grpc.pb.h"

#ifndef HXDEMD_PATH
#error "HXDEMD_PATH must name the hxdemd binary (set by tests/server/CMakeLists.txt)"
#endif

namespace hxdem::server::test_support {

using namespace std::chrono_literals;

// A running hxdemd child process.
class Daemon {
  using Clock = std::chrono::steady_clock;

 public:
  // Starts hxdemd on 127.0.0.1:0 over `data_dir` with `extra` flags; false
  // (with a message in *error) if it does not print its address within 30 s.
  // Its stderr goes to `stderr_path` when given.
  bool Start(const std::string& data_dir, std::string* error,
             const std::vector<std::string>& extra = {}, const std::string& stderr_path = "") {
    std::vector<std::string> args = {"hxdemd", "--listen", "127.0.0.1:0", "--data-dir", data_dir};
    args.insert(args.end(), extra.begin(), extra.end());
    int out[2];
    if (pipe(out) != 0) {
      *error = std::string("pipe: ") + std::strerror(errno);
      return false;
    }
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], STDOUT_FILENO);
      close(out[0]);
      close(out[1]);
      if (file_size_limit > 0) {
        const rlimit limit{file_size_limit, file_size_limit};
        setrlimit(RLIMIT_FSIZE, &limit);
      }
      if (!stderr_path.empty()) {
        const int err = open(stderr_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
        if (err >= 0) dup2(err, STDERR_FILENO);
      }
      std::vector<char*> argv;
      for (std::string& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(HXDEMD_PATH, argv.data());
      _exit(127);
    }
    close(out[1]);
    // Kept open while the child lives, so its stdout never hits a closed pipe.
    stdout_fd_ = out[0];
    std::string text;
    const auto until = Clock::now() + 30s;
    while (Clock::now() < until && text.find('\n') == std::string::npos) {
      pollfd p{stdout_fd_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char buffer[256];
      const ssize_t n = read(stdout_fd_, buffer, sizeof buffer);
      if (n <= 0) break;
      text.append(buffer, static_cast<size_t>(n));
    }
    const std::string marker = "listening on 127.0.0.1:";
    const size_t at = text.find(marker);
    if (at == std::string::npos) {
      *error = "hxdemd printed no address; its stdout was: \"" + text + "\"";
      return false;
    }
    port_ = std::stoi(text.substr(at + marker.size()));
    return port_ > 0;
  }

  // Sends `signal` and waits up to `timeout` for the exit; the wait status,
  // or -1 on timeout (the child is then killed).
  int Stop(int signal, std::chrono::seconds timeout) {
    if (pid_ <= 0) return -1;
    kill(pid_, signal);
    const auto until = Clock::now() + timeout;
    int status = 0;
    while (Clock::now() < until) {
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        close(stdout_fd_);
        return status;
      }
      std::this_thread::sleep_for(10ms);
    }
    kill(pid_, SIGKILL);
    waitpid(pid_, &status, 0);
    pid_ = -1;
    close(stdout_fd_);
    return -1;
  }

  ~Daemon() {
    if (pid_ > 0) Stop(SIGKILL, 5s);
  }

  std::shared_ptr<grpc::Channel> Channel(
      const std::shared_ptr<grpc::ChannelCredentials>& credentials =
          grpc::InsecureChannelCredentials()) const {
    return grpc::CreateChannel("127.0.0.1:" + std::to_string(port_), credentials);
  }
  int port() const { return port_; }
  // RLIMIT_FSIZE of the child [bytes] (a stand-in for a full disk); 0: none.
  rlim_t file_size_limit = 0;
  pid_t pid() const { return pid_; }
  std::unique_ptr<v1::Simulations::Stub> Connect() const {
    return v1::Simulations::NewStub(Channel());
  }

 private:
  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  int port_ = 0;
};

}  // namespace hxdem::server::test_support
