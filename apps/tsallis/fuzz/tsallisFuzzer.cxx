/*=========================================================================
 *  The libFuzzer harness of the tsallis tool: TSALLIS_FUZZ_HARNESS names the
 *  entry function of tsallisFuzzEntries.h it runs (one executable per name,
 *  see CMakeLists.txt). An input the tool would answer with exit code 1 (a
 *  runtime failure, where bad input must give exit code 2 and one line) is
 *  reported as a crash, as are the sanitizers' findings.
 *=========================================================================*/
#include "tsallisFuzzEntries.h"

#include <cstdio>
#include <cstdlib>

#ifndef TSALLIS_FUZZ_HARNESS
#  error "define TSALLIS_FUZZ_HARNESS, e.g. \"image-mha\""
#endif

extern "C" int
LLVMFuzzerTestOneInput(const std::uint8_t * data, std::size_t size)
{
  const tsallis::fuzz::FuzzResult result = tsallis::fuzz::RunHarness(TSALLIS_FUZZ_HARNESS, data, size);
  if (result.exitCode == 1)
  {
    std::fprintf(stderr,
                 "tsallis fuzz %s: exit code 1 (runtime failure) on bad input: %s\n",
                 TSALLIS_FUZZ_HARNESS,
                 result.message.c_str());
    std::abort();
  }
  return 0;
}
