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
// TsallisCaptureStarts TRUTH.tfm FIXED_IMAGE MOVING_IMAGE LEVEL COUNT SEED OUT_DIR
//
// Writes the random starts of `tsallis capture-range` (tsallis::DrawCaptureStart, the generator the study uses:
// start s of misalignment level LEVEL with seed SEED) as OUT_DIR/start_S.tfm (fixed -> moving Euler3DTransform
// about the fixed image's centre), S = 0 .. COUNT - 1, and prints the success threshold the study would use
// (`--success-mm auto`) as "success_mm <mm>". For giving other tools (utilities/compare-peers.sh, elastix) the
// very same starts. Exit code 1 with a one-line message on bad input.
#include "tsallisCaptureRange.h"
#include "tsallisCommon.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

namespace
{
/** A whole-string number in [minimum, maximum], or a UsageError naming the argument. */
double
ParseNumber(const char * text, const char * name, double minimum, double maximum)
{
  char *       end = nullptr;
  const double value = std::strtod(text, &end);
  if (end == text || *end != '\0' || !std::isfinite(value) || value < minimum || value > maximum)
  {
    throw tsallis::UsageError(std::string(name) + " must be a number in [" + std::to_string(minimum) + ", " +
                              std::to_string(maximum) + "], not '" + text + "'");
  }
  return value;
}
} // namespace

int
main(int argc, char * argv[])
{
  return tsallis::RunCommand("TsallisCaptureStarts", [&]() -> int {
    if (argc != 8)
    {
      throw tsallis::UsageError(
        "usage: TsallisCaptureStarts TRUTH.tfm FIXED_IMAGE MOVING_IMAGE LEVEL COUNT SEED OUT_DIR");
    }
    const auto   truthBase = tsallis::ReadTransform(argv[1]);
    const auto * truth = dynamic_cast<const tsallis::CaptureTransformType *>(truthBase.GetPointer());
    if (truth == nullptr)
    {
      throw tsallis::InputError(std::string("'") + argv[1] + "' is not a 3D matrix-and-offset transform");
    }
    const auto                  fixed = tsallis::ReadImage<3>(argv[2]);
    const auto                  moving = tsallis::ReadImage<3>(argv[3]);
    const double                level = ParseNumber(argv[4], "LEVEL", 1e-9, 1e6);
    const auto                  count = static_cast<unsigned int>(ParseNumber(argv[5], "COUNT", 1, 100000));
    const auto                  seed = static_cast<unsigned int>(ParseNumber(argv[6], "SEED", 0, 4294967295.0));
    const std::filesystem::path out(argv[7]);
    std::filesystem::create_directories(out);
    const auto centre = tsallis::CaptureImageCentre(fixed);
    for (unsigned int s = 0; s < count; ++s)
    {
      const auto start = tsallis::DrawCaptureStart(truth, centre, level, s, seed);
      tsallis::WriteTransform(start.transform, (out / ("start_" + std::to_string(s) + ".tfm")).string());
    }
    std::cout << "success_mm " << tsallis::AutoCaptureSuccessThreshold(moving) << '\n';
    return 0;
  });
}
