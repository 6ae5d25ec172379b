/*=========================================================================
 *  tsallis capture-range: experiment 2 of Amaral-Silva et al. (tables 1 and 2).
 *  The study itself is in tsallisCaptureRange.h.
 *=========================================================================*/
#include "tsallisCaptureRange.h"
#include "tsallisCommands.h"
#include "tsallisCommon.h"
#include "tsallisFigureLayouts.h"
#include "tsallisFigures.h"

#include "itkMatrixOffsetTransformBase.h"

#include <filesystem>
#include <iostream>
#include <sstream>

namespace
{
const char * const commandName = "tsallis capture-range";
}

int
tsallis::RunCaptureRangeCommand(int argc, char * argv[])
{
  return tsallis::RunCommand(commandName, [&]() -> int {
    CaptureRangeOptions            options;
    const std::vector<std::string> arguments(argv, argv + argc);
    if (!ParseCaptureRangeArguments(arguments, options, &std::cout))
    {
      return 0;
    }
    CheckOutputDirectory(commandName, "out", options.outputDirectory);
    const std::vector<std::string> inputs{ options.fixedPath, options.movingPath, options.truthPath };
    for (const char * name : { "capture_options.json", "capture.csv", "capture_table.md" })
    {
      CheckNotAnInput(commandName, (std::filesystem::path(options.outputDirectory) / name).string(), inputs);
    }
    if (GetCommonImageDimension(options.fixedPath, options.movingPath) != 3)
    {
      throw InputError(std::string(commandName) + ": the capture-range study needs 3D images");
    }
    const auto   fixed = ReadImage<3>(options.fixedPath);
    const auto   moving = ReadImage<3>(options.movingPath);
    const auto   truthBase = ReadTransform(options.truthPath);
    const auto * truth = dynamic_cast<const CaptureTransformType *>(truthBase.GetPointer());
    if (truth == nullptr || dynamic_cast<const itk::MatrixOffsetTransformBase<double, 3, 3> *>(truth) == nullptr)
    {
      throw InputError(std::string(commandName) + ": '" + options.truthPath +
                       "' is not a 3D rigid or affine transform (" + truthBase->GetNameOfClass() + ")");
    }
    const auto summary = RunCaptureRangeStudy(fixed, moving, truth, options, options.quiet ? nullptr : &std::cerr);
    // The figures of the table (heat maps: composed in memory, no display needed).
    std::vector<std::string> figures;
    for (const auto & named : MakeCaptureRangeFigures(
           options.outputDirectory, CaptureModalityFromPath(options.movingPath), summary.successMm))
    {
      figures.push_back((std::filesystem::path(options.outputDirectory) / named.FileName).string());
      WriteHeatMapPng(named.Map, figures.back());
    }
    if (!options.quiet)
    {
      std::ostringstream os;
      if (options.mergeOnly)
      {
        os << "merged the rows of " << options.outputDirectory << " into " << summary.tablePath << '\n';
      }
      else
      {
        os << "capture-range: " << summary.performed << " registrations run (" << summary.failed << " failed), "
           << summary.alreadyDone << " already done, " << summary.shardRows << " rows in this shard of "
           << summary.total << "; success below " << summary.successMm << " mm mean corner error; " << summary.seconds
           << " s\n  " << summary.csvPath << "\n  " << summary.tablePath << '\n';
      }
      for (const auto & f : figures)
      {
        os << "  " << f << '\n';
      }
      std::cout << os.str();
    }
    return 0;
  });
}
