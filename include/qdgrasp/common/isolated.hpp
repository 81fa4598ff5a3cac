// qdgrasp/common/isolated.hpp: running a third-party reader on an untrusted file in a child
// process, with a time limit (issue 18). assimp 5.2 loops forever on some malformed PLY files and
// libhdf5 1.10 on some corrupt heaps (found by tests/fuzz): code we do not build and cannot fix.
// In a child, a hang becomes a clear error after `timeout_seconds` and a crash an error naming
// the signal, and the calling process (a dataset of hundreds of objects, a Python session) goes
// on. The child's answer comes back through a pipe as bytes the caller serialises.
#pragma once

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <string>

#include "qdgrasp/common/error.hpp"

namespace qdgrasp {

/// What a reader run in a child process could not give: it ran past its time limit or was
/// killed by a signal (a crash of the third-party code). `what` names the file.
class IsolatedFailure : public Error {
 public:
  using Error::Error;
};

/// How long a reader process may take over one file: $QDGRASP_READER_TIMEOUT seconds, default 300
/// (a million-triangle mesh takes seconds).
[[nodiscard]] inline double reader_timeout_seconds() {
  const char* text = std::getenv("QDGRASP_READER_TIMEOUT");
  if (text == nullptr || *text == '\0') return 300.0;
  char* end = nullptr;
  const double t = std::strtod(text, &end);
  QDGRASP_THROW_UNLESS(end != text && *end == '\0' && t > 0.0 && t < 1e7, "QDGRASP_READER_TIMEOUT: seconds > 0, got '",
                       text, "'");
  return t;
}

/// Runs `work` (returning the bytes of its result) in a forked child and returns those bytes.
/// A qdgrasp::Error thrown in the child is thrown again here with the same message (as
/// InvalidArgument: the file was bad); a child that runs past `timeout_seconds` is killed and an
/// IsolatedFailure names `what`; so does one that dies of a signal.
template <typename Work>
std::string run_isolated(Work&& work, double timeout_seconds, const std::string& what) {
  int fds[2];
  QDGRASP_THROW_UNLESS(::pipe(fds) == 0, what, ": cannot create a pipe: ", std::strerror(errno));
  const pid_t pid = ::fork();
  if (pid < 0) {
    ::close(fds[0]);
    ::close(fds[1]);
    throw Error(what + ": cannot fork a reader process: " + std::strerror(errno));
  }
  if (pid == 0) {  // the child: one answer, 'K' + bytes or 'E' + message, then _exit
    ::close(fds[0]);
    std::string answer(1, 'K');
    try {
      answer += work();
    } catch (const std::exception& e) {
      answer.assign(1, 'E');
      answer += e.what();
    } catch (...) {
      answer = "Eunknown error";
    }
    const char* p = answer.data();
    std::size_t left = answer.size();
    while (left > 0) {
      const ssize_t n = ::write(fds[1], p, left);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) ::_exit(3);
      p += n;
      left -= std::size_t(n);
    }
    ::_exit(0);  // no atexit handlers, no flushing of the parent's buffers
  }
  ::close(fds[1]);
  std::string bytes;
  bool timed_out = false;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_seconds);
  char buf[1 << 16];
  while (true) {
    const double left = std::chrono::duration<double>(deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      timed_out = true;
      break;
    }
    pollfd p{fds[0], POLLIN, 0};
    const int ready = ::poll(&p, 1, int(left * 1000.0) + 1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;  // the deadline is checked above
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;  // the child closed its end: done or dead
    bytes.append(buf, std::size_t(n));
  }
  ::close(fds[0]);
  if (timed_out) ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (timed_out) {
    throw IsolatedFailure(what + ": the reader did not finish within " + std::to_string(int(timeout_seconds)) +
                          " s and was stopped (a malformed or far too large file)");
  }
  if (WIFSIGNALED(status)) {
    throw IsolatedFailure(what + ": the reader crashed on this file (signal " + std::to_string(WTERMSIG(status)) +
                          "): a malformed file");
  }
  if (bytes.empty() || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw IsolatedFailure(what + ": the reader process failed (exit status " +
                          std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
  if (bytes[0] == 'E') throw InvalidArgument(bytes.substr(1));
  return bytes.substr(1);
}

}  // namespace qdgrasp
