// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// Running the command-line tools from tests: the tools are built next to the
// test binaries. RunTool runs one in a child process, optionally under a
// file size limit (RLIMIT_FSIZE, SIGXFSZ ignored: writes fail with EFBIG as
// on a full disk), and returns its exit code and output.
#ifndef FPGA_DEPTH_MAPPER_TEST_TOOLS_TOOL_TEST_UTIL_H_
#define FPGA_DEPTH_MAPPER_TEST_TOOLS_TOOL_TEST_UTIL_H_

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fdm {
namespace testing_util {

inline std::string ToolDir() {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof(buf) - 1);
  if (n <= 0) return ".";
  buf[n] = '\0';
  const std::string path(buf);
  return path.substr(0, path.rfind('/'));
}

inline std::string ToolPath(const std::string& tool) { return ToolDir() + "/" + tool; }

inline bool ToolBuilt(const std::string& tool) {
  return access(ToolPath(tool).c_str(), X_OK) == 0;
}

struct ToolRun {
  int exit_code = -1;  ///< -1: killed by a signal (term_signal)
  int term_signal = 0;
  std::string output;  ///< stdout and stderr
};

struct RunLimits {
  long file_size_limit = -1;  ///< bytes (RLIMIT_FSIZE), -1 = none
  /// Send this signal once the output contains `signal_after` (0 = never).
  int signal = 0;
  std::string signal_after;
};

/// Runs ToolPath(tool) with `args` and returns what happened.
inline ToolRun RunTool(const std::string& tool, const std::vector<std::string>& args,
                       const RunLimits& limits = {}) {
  int pipe_fd[2];
  ToolRun r;
  if (pipe(pipe_fd) != 0) return r;
  const std::string exe = ToolPath(tool);
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(pipe_fd[1], 1);
    dup2(pipe_fd[1], 2);
    close(pipe_fd[0]);
    close(pipe_fd[1]);
    if (limits.file_size_limit >= 0) {
      signal(SIGXFSZ, SIG_IGN);
      struct rlimit rl;
      rl.rlim_cur = rl.rlim_max = static_cast<rlim_t>(limits.file_size_limit);
      setrlimit(RLIMIT_FSIZE, &rl);
    }
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(exe.c_str()));
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  close(pipe_fd[1]);
  bool signalled = false;
  char buf[4096];
  while (true) {
    const ssize_t n = read(pipe_fd[0], buf, sizeof(buf));
    if (n <= 0) break;
    r.output.append(buf, static_cast<size_t>(n));
    if (limits.signal != 0 && !signalled &&
        r.output.find(limits.signal_after) != std::string::npos) {
      kill(pid, limits.signal);
      signalled = true;
    }
  }
  close(pipe_fd[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  return r;
}

/// A fresh temporary folder (fdm_<tag>_XXXXXX), removed at the end of the test.
class TempDir {
 public:
  explicit TempDir(const std::string& tag = "test") {
    std::string tmpl =
        (std::filesystem::temp_directory_path() / ("fdm_" + tag + "_XXXXXX")).string();
    if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed");
    path_ = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string operator/(const std::string& rel) const {
    return (std::filesystem::path(path_) / rel).string();
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// The message of the exception `f` throws, or "" if it throws none.
template <typename F>
std::string ErrorOf(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

inline std::string ReadFile(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace testing_util
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TEST_TOOLS_TOOL_TEST_UTIL_H_
