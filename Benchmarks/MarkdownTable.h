// The benchmark tables' text: fixed-point numbers and markdown rows, shared by the synthetic
// tables (RunBenchmark.cxx) and the real-data tables (RealData.cxx).
#pragma once

#include <cstdio>
#include <string>
#include <vector>

namespace voxeltet
{
/// v with `digits` digits after the point.
inline std::string Fixed(double v, int digits)
{
  char text[64];
  std::snprintf(text, sizeof(text), "%.*f", digits, v);
  return text;
}

/// One markdown table row: "| a | b |\n".
inline std::string MarkdownRow(const std::vector<std::string>& cells)
{
  std::string line = "|";
  for (const auto& c : cells)
    line += " " + c + " |";
  return line + "\n";
}

/// The header row and its "---" separator row.
inline std::string MarkdownHeader(const std::vector<std::string>& names)
{
  return MarkdownRow(names) + MarkdownRow(std::vector<std::string>(names.size(), "---"));
}
} // namespace voxeltet
