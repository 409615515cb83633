// The stage benchmarks' usage messages: on stdout for -h / --help (exit 0), on stderr with the
// reason for a bad command line (exit 2).
#pragma once

#include <cstdio>
#include <cstring>

namespace voxeltet
{
/// True when argv holds -h or --help; the usage is then printed on stdout.
inline bool AskedForHelp(int argc, char** argv, const char* usage)
{
  for (int a = 1; a < argc; ++a)
  {
    if (std::strcmp(argv[a], "-h") == 0 || std::strcmp(argv[a], "--help") == 0)
    {
      std::fputs(usage, stdout);
      return true;
    }
  }
  return false;
}

/// Prints the reason and the usage on stderr; returns the exit code 2.
inline int BadUsage(const char* usage, const char* reason, const char* what)
{
  std::fprintf(stderr, "%s: %s\n%s", reason, what, usage);
  return 2;
}
} // namespace voxeltet
