/*=========================================================================
 *  tsallis: register images with Tsallis and Shannon information measures and
 *  run the validation experiments of Amaral-Silva et al.
 *=========================================================================*/
#include "tsallisCommands.h"

#include <cstring>
#include <iostream>
#include <string>

namespace
{
struct Command
{
  const char * name;
  int (*run)(int, char **);
  const char * summary;
};

const Command commands[] = {
  { "register", tsallis::RunRegisterCommand, "register a moving image to a fixed image" },
  { "phantom",
    tsallis::RunPhantomCommand,
    "synthesise a RIRE-like MR/CT/PET patient with known poses (five generators)" },
  { "overlap", tsallis::RunOverlapCommand, "experiment 1: the half-circle overlap simulation" },
  { "clinical", tsallis::RunClinicalCommand, "experiment 3: RIRE-protocol accuracy over patients and measures" },
  { "report", tsallis::RunReportCommand, "gather a study directory's tables and figures into report.md" },
  { "capture-range", tsallis::RunCaptureRangeCommand, "experiment 2: capture range from random starts (tables 1, 2)" },
};

void
PrintUsage(std::ostream & os)
{
  os << "Usage: tsallis <command> [options]\n\nCommands:\n";
  for (const auto & c : commands)
  {
    os << "  " << c.name << std::string(16 - std::strlen(c.name), ' ') << c.summary << '\n';
  }
  os << "\nRun 'tsallis <command> --help' for the options of a command, 'tsallis --version' for the version.\n";
}
} // namespace

int
main(int argc, char * argv[])
{
  if (argc < 2)
  {
    PrintUsage(std::cerr);
    return 2;
  }
  const std::string name = argv[1];
  if (name == "--help" || name == "-h" || name == "help")
  {
    PrintUsage(std::cout);
    return 0;
  }
  if (name == "--version")
  {
    std::cout << "tsallis " << TSALLIS_VERSION << '\n';
    return 0;
  }
  for (const auto & c : commands)
  {
    if (name == c.name)
    {
      return c.run(argc - 2, argv + 2);
    }
  }
  std::cerr << "tsallis: unknown command '" << name << "' (run 'tsallis --help' for the list)\n";
  return 2;
}
