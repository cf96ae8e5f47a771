// Runs the built innik as a real process and checks how it refuses bad
// input (shared by the CLI suites; INNIK_CLI_PATH names the binary).
#pragma once

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <stdexcept>
#include <string>
#include <vector>

namespace innik {

struct Outcome {
  int status = -1;     // exit status, or 128 + signal
  std::string output;  // stdout and stderr together
};

// Runs the built innik (or `program`) with `args`; stdout and stderr go to
// one pipe. With as_user != 0 (root only), the child drops to that user id.
inline Outcome run_innik(const std::vector<std::string>& args, long address_space_limit = 0,
                         uid_t as_user = 0, const std::string& program = INNIK_CLI_PATH) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    if (address_space_limit > 0) {
      const rlimit limit{static_cast<rlim_t>(address_space_limit),
                         static_cast<rlim_t>(address_space_limit)};
      ::setrlimit(RLIMIT_AS, &limit);
    }
    ::dup2(fds[1], 1);
    ::dup2(fds[1], 2);
    ::close(fds[0]);
    ::close(fds[1]);
    if (as_user != 0 && (::setgid(as_user) != 0 || ::setuid(as_user) != 0)) ::_exit(126);
    std::vector<char*> argv;
    std::string name = program;
    argv.push_back(name.data());
    std::vector<std::string> copy = args;
    for (std::string& a : copy) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  ::close(fds[1]);
  Outcome r;
  char buf[4096];
  ssize_t n;
  while ((n = ::read(fds[0], buf, sizeof buf)) > 0)
    r.output.append(buf, static_cast<std::size_t>(n));
  ::close(fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  r.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

inline std::string joined(const std::vector<std::string>& args) {
  std::string s = "innik";
  for (const auto& a : args) s += " '" + a + "'";
  return s;
}

inline int g_cases = 0;  // bad inputs tried, printed at the end (docs/reliability.md)

// Exit status 2, exactly one line of output, naming `keyword`.
inline void expect_rejected(const std::vector<std::string>& args, const std::string& keyword,
                            long address_space_limit = 0, uid_t as_user = 0,
                            const std::string& program = INNIK_CLI_PATH) {
  ++g_cases;
  const Outcome r = run_innik(args, address_space_limit, as_user, program);
  SCOPED_TRACE(joined(args) + "\n" + r.output);
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.output, ::testing::HasSubstr(keyword));
  ASSERT_FALSE(r.output.empty());
  EXPECT_EQ(r.output.back(), '\n');
  EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1) << "more than one line";
  EXPECT_THAT(r.output, ::testing::Not(::testing::HasSubstr("terminate called")));
  EXPECT_THAT(r.output, ::testing::Not(::testing::HasSubstr("what():")));
}

}  // namespace innik
