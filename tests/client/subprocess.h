// Child processes for the client end-to-end test: run `hxdem` and `hxdemd`
// as real executables, capture their output, bound their run time.
//
// Output goes to files in a scratch directory rather than pipes, so a chatty
// child can never block on a full pipe while the test waits for it.
#pragma once

#include <sys/types.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace hxdem::testing {

struct ProcessResult {
  int exit_code = -1;     // -1: killed after the timeout (or by a signal)
  bool timed_out = false;
  std::string out, err;   // everything written to stdout / stderr
  double seconds = 0;     // wall time from start to exit
};

// A started child. Movable, not copyable; the destructor kills a child that
// is still running (SIGKILL) and reaps it.
class Child {
 public:
  // Starts `argv[0]` with `argv`. `env` entries override the inherited
  // environment; a value of nullopt removes the variable. Output is written to
  // `scratch_dir`/<unique>.out/.err. Returns nullopt (with a message in
  // `error`) when the process cannot be started.
  static std::optional<Child> Spawn(const std::vector<std::string>& argv,
                                    const std::map<std::string, std::optional<std::string>>& env,
                                    const std::string& scratch_dir, std::string* error);

  Child(Child&& other) noexcept;
  Child& operator=(Child&&) = delete;
  Child(const Child&) = delete;
  ~Child();

  pid_t pid() const { return pid_; }

  // Waits for exit, at most `timeout_s`; on timeout kills it (SIGKILL).
  ProcessResult Wait(double timeout_s);

  // Sends `signal` (e.g. SIGTERM).
  void Signal(int signal);

  // What the child has written to stdout so far.
  std::string StdoutSoFar() const;
  std::string StderrSoFar() const;

 private:
  Child(pid_t pid, std::string out_path, std::string err_path, double start_s);

  pid_t pid_ = -1;  // -1 once reaped
  std::string out_path_, err_path_;
  double start_s_ = 0;
};

// Runs to completion (or `timeout_s`).
ProcessResult RunProcess(const std::vector<std::string>& argv,
                         const std::map<std::string, std::optional<std::string>>& env,
                         const std::string& scratch_dir, double timeout_s);

// A TCP port on 127.0.0.1 with nothing listening: bound once by the OS, then
// closed. 0 on failure.
int UnusedLocalPort();

// Monotonic seconds.
double NowSeconds();

}  // namespace hxdem::testing
