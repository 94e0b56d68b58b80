// Child processes (see child_process.hpp).
#include "supervisor/child_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace detour {

std::string ExitStatus::str() const {
  return exited ? "exit code " + std::to_string(code) : std::string("signal ") + strsignal(code);
}

ChildProcess ChildProcess::spawn(const std::vector<std::string>& argv, const SpawnOptions& opts) {
  if (argv.empty()) throw std::runtime_error("spawn: empty command");
  // Report exec failures through a close-on-exec pipe.
  int err_pipe[2];
  if (pipe2(err_pipe, O_CLOEXEC) != 0) throw std::runtime_error("spawn: pipe failed");
  pid_t parent = getpid();
  pid_t pid = fork();
  if (pid < 0) throw std::runtime_error("spawn: fork failed");
  if (pid == 0) {
    close(err_pipe[0]);
    if (opts.own_process_group) setpgid(0, 0);
    if (opts.die_with_parent) {
      prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (getppid() != parent) _exit(127);
    }
    if (!opts.log_file.empty()) {
      int fd = open(opts.log_file.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (fd >= 0) {
        dup2(fd, STDOUT_FILENO);
        dup2(fd, STDERR_FILENO);
        close(fd);
      }
    }
    if (opts.nice > 0) setpriority(PRIO_PROCESS, 0, getpriority(PRIO_PROCESS, 0) + opts.nice);
    int devnull = open("/dev/null", O_RDONLY);
    if (devnull >= 0) dup2(devnull, STDIN_FILENO);
    for (const auto& [k, v] : opts.env) setenv(k.c_str(), v.c_str(), 1);
    ::signal(SIGINT, SIG_DFL);
    ::signal(SIGTERM, SIG_DFL);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    int e = errno;
    (void)!write(err_pipe[1], &e, sizeof e);
    _exit(127);
  }
  close(err_pipe[1]);
  int e = 0;
  ssize_t n = read(err_pipe[0], &e, sizeof e);
  close(err_pipe[0]);
  if (opts.own_process_group) setpgid(pid, pid);  // also from the parent, to avoid a race
  ChildProcess c;
  c.pid_ = pid;
  c.group_ = opts.own_process_group;
  if (n == sizeof e) {
    c.wait(1.0);
    throw std::runtime_error("cannot start " + argv[0] + ": " + std::strerror(e));
  }
  return c;
}

ChildProcess::ChildProcess(ChildProcess&& o) noexcept : pid_(o.pid_), group_(o.group_), status_(o.status_) {
  o.pid_ = -1;
}

ChildProcess& ChildProcess::operator=(ChildProcess&& o) noexcept {
  if (this != &o) {
    if (pid_ > 0 && !status_) stop(0.2, 0.2);
    pid_ = o.pid_;
    group_ = o.group_;
    status_ = o.status_;
    o.pid_ = -1;
  }
  return *this;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) stop(0.5, 0.5);
}

static std::optional<ExitStatus> decode(int st) {
  if (WIFEXITED(st)) return ExitStatus{true, WEXITSTATUS(st)};
  if (WIFSIGNALED(st)) return ExitStatus{false, WTERMSIG(st)};
  return std::nullopt;
}

bool ChildProcess::running() {
  if (pid_ <= 0 || status_) return false;
  int st = 0;
  pid_t r = waitpid(pid_, &st, WNOHANG);
  if (r == pid_) status_ = decode(st);
  return !status_;
}

std::optional<ExitStatus> ChildProcess::wait(double timeout_s) {
  auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (running()) {
    if (std::chrono::steady_clock::now() >= deadline) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  return status_;
}

void ChildProcess::signal(int sig) {
  if (pid_ <= 0) return;
  if (group_) ::kill(-pid_, sig);
  if (!status_) ::kill(pid_, sig);
}

ExitStatus ChildProcess::stop(double int_grace_s, double term_grace_s) {
  if (!running()) {
    if (group_) ::kill(-pid_, SIGKILL);  // leftovers in the group
    return status_.value_or(ExitStatus{});
  }
  signal(SIGINT);
  if (auto s = wait(int_grace_s)) return *s;
  signal(SIGTERM);
  if (auto s = wait(term_grace_s)) return *s;
  signal(SIGKILL);
  return wait(5.0).value_or(ExitStatus{false, SIGKILL});
}

}  // namespace detour
