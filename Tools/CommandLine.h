// The option table of the voxeltet tool: long options in kebab-case bound to setters, with the
// defaults read from the objects they configure (never restated here).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace voxeltet
{
/// "NumberOfClusters" -> "number-of-clusters": a filter parameter's option name.
std::string KebabCase(const std::string& upperCamel);

struct CommandLineOption
{
  std::string Name;  // long name without "--"
  char Short = 0;    // optional one-letter alias ("-n")
  std::string Group; // the section of --help (the filter's name)
  std::string Help;
  std::string ValueName;                                       // empty for a flag without value
  std::function<std::string()> Default;                        // current value, shown in --help
  std::function<bool(const std::string&, std::string&)> Apply; // false + message if invalid
};

class CommandLine
{
public:
  /// Adds an option. An option whose name is already there (a parameter that several filters
  /// share, like BackgroundLabel) is merged into the first: one option that sets them all.
  void Add(CommandLineOption option);
  /// Parses argv; options are applied in order. Returns false with a message on an unknown
  /// option, a missing or invalid value. Arguments that are not options go to Positional.
  bool Parse(int argc, const char* const* argv, std::string& error);
  void PrintHelp(std::ostream& out) const;
  /// True when the command line gave the option (by its long name).
  bool WasGiven(const std::string& name) const;

  std::vector<std::string> Positional;

private:
  const CommandLineOption* Find(const std::string& name) const;
  std::vector<CommandLineOption> Options;
  std::vector<std::string> Given;
};

/// Value parsers shared by the bindings; false with a message when text is not a value.
bool ParseInt(const std::string& text,
  long long minimum,
  long long maximum,
  long long& value,
  std::string& error);
bool ParseDouble(const std::string& text,
  double minimum,
  double maximum,
  double& value,
  std::string& error);
bool ParseBool(const std::string& text, bool& value, std::string& error);
} // namespace voxeltet
