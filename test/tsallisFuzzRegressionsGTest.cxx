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
// The inputs the libFuzzer harnesses (apps/tsallis/fuzz/, utilities/fuzz.sh) found, kept under
// test/fuzz-regressions/<harness>/, fed through the same entry function as their harness, built with the normal
// compiler: each must be read (exit code 0) or refused with one line (exit code 2), never a runtime failure (exit
// code 1), a crash or a hang. Also a few inputs every harness must refuse cleanly: empty, and bytes of no format.
#include "tsallisFuzzEntries.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

namespace
{
namespace fs = std::filesystem;

std::vector<std::uint8_t>
ReadBytes(const fs::path & path)
{
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void
ExpectCleanResult(const std::string & harness, const std::vector<std::uint8_t> & bytes, const std::string & what)
{
  const auto result = tsallis::fuzz::RunHarness(harness, bytes.data(), bytes.size());
  EXPECT_TRUE(result.exitCode == 0 || result.exitCode == 2)
    << harness << " on " << what << ": exit code " << result.exitCode << ": " << result.message;
  EXPECT_EQ(result.message.find('\n'), std::string::npos) << harness << " on " << what << ": " << result.message;
}
} // namespace

TEST(TsallisFuzzRegressions, EveryFoundInputIsReadOrRefusedWithOneLine)
{
  const fs::path root(TSALLIS_FUZZ_REGRESSIONS);
  ASSERT_TRUE(fs::is_directory(root)) << root;
  const auto  harnesses = tsallis::fuzz::HarnessNames();
  std::size_t inputs = 0;
  for (const auto & entry : fs::directory_iterator(root))
  {
    if (!entry.is_directory())
    {
      continue;
    }
    const std::string harness = entry.path().filename().string();
    ASSERT_NE(std::find(harnesses.begin(), harnesses.end(), harness), harnesses.end())
      << "test/fuzz-regressions/" << harness << " names no harness";
    for (const auto & file : fs::directory_iterator(entry.path()))
    {
      if (file.is_regular_file() && file.path().extension() != ".md")
      {
        ExpectCleanResult(harness, ReadBytes(file.path()), file.path().filename().string());
        ++inputs;
      }
    }
  }
  EXPECT_GT(inputs, 0u);
}

TEST(TsallisFuzzRegressions, EmptyAndFormatlessInputsAreRefusedWithOneLine)
{
  const std::vector<std::uint8_t> empty;
  const std::vector<std::uint8_t> garbage{ 0x00, 0xff, 0x7f, 0x80, 'x', '\n', 0x01, '=', ',', '"', 0x1b };
  for (const auto & harness : tsallis::fuzz::HarnessNames())
  {
    ExpectCleanResult(harness, empty, "an empty input");
    ExpectCleanResult(harness, garbage, "11 bytes of no format");
  }
}
