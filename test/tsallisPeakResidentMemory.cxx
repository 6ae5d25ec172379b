/*=========================================================================
 *
 *  Copyright NumFOCUS
 *
 *  Licensed under the Apache License, Version 2.0 (the "License");
 *  you may not use this file except in compliance with the License.
 *  You may obtain a copy of the License at
 *
 *         http://www.apache.org/licenses/LICENSE-2.0.txt
 *
 *  Unless required by applicable law or agreed to in writing, software
 *  distributed under the License is distributed on an "AS IS" BASIS,
 *  WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
 *  See the License for the specific language governing permissions and
 *  limitations under the License.
 *
 *=========================================================================*/

// TsallisPeakResidentMemory REPORT COMMAND [ARGUMENT...]
//
// Runs COMMAND, waits for it, writes its peak resident memory in KiB (wait4's ru_maxrss) to the file REPORT and exits
// with COMMAND's exit status (128 + the signal's number when a signal ended it; 127 when it could not be started).
//
// Why a separate program: Linux counts in a child's ru_maxrss the resident set of the process it was forked from
// (exec records the high-water mark of the address space it replaces, and that is the parent's copy). A test process
// that earlier tests made large would therefore see its own size in every child it measures. Forked from this small
// program, COMMAND's figure includes only this program's few resident pages besides its own.

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>

int
main(int argc, char * argv[])
{
  if (argc < 3)
  {
    std::fprintf(stderr, "usage: %s REPORT COMMAND [ARGUMENT...]\n", argv[0]);
    return 2;
  }
  const pid_t child = ::fork();
  if (child < 0)
  {
    std::perror("TsallisPeakResidentMemory: fork");
    return 127;
  }
  if (child == 0)
  {
    ::execv(argv[2], argv + 2);
    std::perror("TsallisPeakResidentMemory: execv");
    std::_Exit(127);
  }
  int           status = 0;
  struct rusage usage
  {};
  pid_t waited = 0;
  while ((waited = ::wait4(child, &status, 0, &usage)) < 0 && errno == EINTR)
  {}
  if (waited != child)
  {
    std::perror("TsallisPeakResidentMemory: wait4");
    return 127;
  }
  std::FILE * report = std::fopen(argv[1], "w");
  if (report == nullptr || std::fprintf(report, "%ld\n", usage.ru_maxrss) < 0 || std::fclose(report) != 0)
  {
    std::perror("TsallisPeakResidentMemory: cannot write the report");
    return 127;
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
