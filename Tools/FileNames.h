// The file-name tests of the tool's readers and writers: one copy.
#pragma once

#include <algorithm>
#include <cctype>
#include <string>

namespace voxeltet
{
inline std::string LowerCase(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

inline bool EndsWith(const std::string& s, const std::string& suffix)
{
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
} // namespace voxeltet
