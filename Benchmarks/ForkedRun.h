// SPDX-License-Identifier: BSD-3-Clause
// Runs one measurement in a forked child, so that it has the process, its page faults and
// its peak memory to itself; the child sends back a plain struct through a pipe.
#ifndef TreeRemodel_ForkedRun_h
#define TreeRemodel_ForkedRun_h

#include <sys/wait.h>
#include <unistd.h>

#include <type_traits>

namespace treebench
{
/// `result` = work() computed in a child process; false where the child failed.
template<typename Result, typename Work>
bool RunInChild(Work&& work, Result& result)
{
  static_assert(std::is_trivially_copyable<Result>::value, "the result crosses a pipe");
  int fds[2];
  if (pipe(fds) != 0)
  {
    return false;
  }
  const pid_t child = fork();
  if (child < 0)
  {
    close(fds[0]);
    close(fds[1]);
    return false;
  }
  if (child == 0)
  {
    close(fds[0]);
    const Result r = work();
    const bool written = write(fds[1], &r, sizeof(r)) == static_cast<ssize_t>(sizeof(r));
    close(fds[1]);
    _exit(written ? 0 : 1);
  }
  close(fds[1]);
  const bool read = ::read(fds[0], &result, sizeof(result)) == static_cast<ssize_t>(sizeof(result));
  close(fds[0]);
  int status = 0;
  waitpid(child, &status, 0);
  return read && WIFEXITED(status) && WEXITSTATUS(status) == 0;
}
} // namespace treebench

#endif
