// Child processes: spawn in their own process group (killed if the parent dies), wait with a
// timeout, stop with SIGINT -> SIGTERM -> SIGKILL escalation. Used by the supervisor and the tests.
#pragma once

#include <sys/types.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace detour {

struct SpawnOptions {
  std::string log_file;                        // stdout+stderr go here ("" = inherit)
  std::map<std::string, std::string> env;      // added to the environment
  bool own_process_group = true;
  bool die_with_parent = true;                 // PR_SET_PDEATHSIG(SIGKILL)
  int nice = 0;                                // added niceness (0..19), inherited by its children
};

struct ExitStatus {
  bool exited = false;     // normal exit (else killed by a signal)
  int code = 0;            // exit code, or the signal number
  std::string str() const;
};

class ChildProcess {
 public:
  ChildProcess() = default;
  // Throws std::runtime_error when the program cannot be started.
  static ChildProcess spawn(const std::vector<std::string>& argv, const SpawnOptions& opts = {});
  ChildProcess(ChildProcess&& o) noexcept;
  ChildProcess& operator=(ChildProcess&& o) noexcept;
  ~ChildProcess();  // kills a child still running

  pid_t pid() const { return pid_; }
  bool running();  // reaps without blocking
  std::optional<ExitStatus> exit_status() const { return status_; }
  // Waits up to timeout_s; nullopt when still running.
  std::optional<ExitStatus> wait(double timeout_s);
  void signal(int sig);  // to the whole group when it has one
  // SIGINT, then SIGTERM, then SIGKILL, each after its grace period; returns how it ended.
  ExitStatus stop(double int_grace_s = 1.0, double term_grace_s = 1.0);

 private:
  pid_t pid_ = -1;
  bool group_ = false;
  std::optional<ExitStatus> status_;
};

}  // namespace detour
