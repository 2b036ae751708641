// Starts a program as a child process, for tests of the real binaries:
// start-up flags, signals and exit codes.
#ifndef RADISH_TESTS_TESTING_SUBPROCESS_H_
#define RADISH_TESTS_TESTING_SUBPROCESS_H_

#include <sys/types.h>

#include <chrono>
#include <optional>
#include <string>
#include <vector>

namespace radish::testing {

class Subprocess {
 public:
  // Starts `argv[0]` with the arguments; stdout and stderr go to `log_path`
  // (or are inherited when it is empty).
  Subprocess(std::vector<std::string> argv, const std::string& log_path = "");
  ~Subprocess();  // SIGKILLs the child if it is still running

  pid_t pid() const { return pid_; }
  void Signal(int sig);
  // The exit code, or 128 + signal; nullopt when it is still running after
  // `timeout`.
  std::optional<int> Wait(std::chrono::milliseconds timeout);

 private:
  pid_t pid_ = -1;
  std::optional<int> exit_code_;
};

// A TCP port on 127.0.0.1 that was free a moment ago.
int FreeLoopbackPort();

// Runs a command to completion; returns its exit code and fills `output`
// with stdout and stderr.
int RunCommand(const std::vector<std::string>& argv, std::string* output);

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_SUBPROCESS_H_
