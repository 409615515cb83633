// PeakMemoryKiB (ProcessMemory.h): Linux's /proc/<pid>/status.
#include "Common/ProcessMemory.h"

#include <fstream>
#include <sstream>
#include <string>

namespace voxeltet
{
long PeakMemoryKiB()
{
  return PeakMemoryKiBOf(0);
}

long PeakMemoryKiBOf(int pid)
{
  std::ifstream status(pid > 0 ? "/proc/" + std::to_string(pid) + "/status" : "/proc/self/status");
  std::string line;
  while (std::getline(status, line))
  {
    if (line.rfind("VmHWM:", 0) == 0)
    {
      std::istringstream in(line.substr(6));
      long kib = 0;
      in >> kib;
      return kib;
    }
  }
  return 0;
}
} // namespace voxeltet
