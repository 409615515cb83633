#include "CommandLine.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iomanip>
#include <ostream>
#include <sstream>

namespace voxeltet
{
std::string KebabCase(const std::string& upperCamel)
{
  std::string out;
  for (std::size_t i = 0; i < upperCamel.size(); ++i)
  {
    const unsigned char c = static_cast<unsigned char>(upperCamel[i]);
    // A capital starts a word, except inside an acronym ("IsoValue", "NumberOfTets").
    const bool startsWord =
      std::isupper(c) && i > 0 &&
      (std::islower(static_cast<unsigned char>(upperCamel[i - 1])) ||
        (i + 1 < upperCamel.size() && std::islower(static_cast<unsigned char>(upperCamel[i + 1]))));
    if (startsWord)
    {
      out += '-';
    }
    out += static_cast<char>(std::tolower(c));
  }
  return out;
}

void CommandLine::Add(CommandLineOption option)
{
  for (auto& existing : this->Options)
  {
    if (existing.Name != option.Name)
    {
      continue;
    }
    auto first = existing.Apply;
    auto second = option.Apply;
    existing.Apply = [first, second](const std::string& value, std::string& error)
    { return first(value, error) && second(value, error); };
    auto firstDefault = existing.Default;
    auto secondDefault = option.Default;
    if (firstDefault && secondDefault)
    {
      // Shown once when the filters agree (they should), both otherwise.
      existing.Default = [firstDefault, secondDefault]
      {
        const std::string a = firstDefault(), b = secondDefault();
        return a == b ? a : a + " / " + b;
      };
    }
    // "Clustering (vtkDiscreteCVDClustering)" -> "(also vtkDiscreteCVDClustering)".
    const auto open = option.Group.find('(');
    existing.Help +=
      " (also " + (open == std::string::npos ? option.Group + ")" : option.Group.substr(open + 1));
    return;
  }
  this->Options.push_back(std::move(option));
}

bool CommandLine::WasGiven(const std::string& name) const
{
  return std::find(this->Given.begin(), this->Given.end(), name) != this->Given.end();
}

const CommandLineOption* CommandLine::Find(const std::string& name) const
{
  for (const auto& o : this->Options)
  {
    if (o.Name == name || (name.size() == 1 && o.Short == name[0]))
    {
      return &o;
    }
  }
  return nullptr;
}

bool CommandLine::Parse(int argc, const char* const* argv, std::string& error)
{
  for (int i = 1; i < argc; ++i)
  {
    std::string arg = argv[i];
    if (arg.size() < 2 || arg[0] != '-' || (arg[1] != '-' && arg.size() != 2))
    {
      this->Positional.push_back(arg);
      continue;
    }
    std::string name = arg.substr(arg[1] == '-' ? 2 : 1);
    std::string value;
    bool hasValue = false;
    if (const auto eq = name.find('='); eq != std::string::npos)
    {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      hasValue = true;
    }
    const CommandLineOption* option = this->Find(name);
    if (!option)
    {
      error = "unknown option '" + arg + "' (see --help)";
      return false;
    }
    if (!option->ValueName.empty() && !hasValue)
    {
      if (i + 1 >= argc)
      {
        error = "option '" + arg + "' needs a value " + option->ValueName;
        return false;
      }
      value = argv[++i];
    }
    else if (option->ValueName.empty() && hasValue)
    {
      error = "option '--" + name + "' takes no value";
      return false;
    }
    std::string why;
    if (!option->Apply(value, why))
    {
      error = "invalid value '" + value + "' for --" + option->Name + ": " + why;
      return false;
    }
    this->Given.push_back(option->Name);
  }
  return true;
}

void CommandLine::PrintHelp(std::ostream& out) const
{
  std::string group;
  for (const auto& o : this->Options)
  {
    if (o.Group != group)
    {
      group = o.Group;
      out << "\n" << group << ":\n";
    }
    std::string left = "  ";
    left += o.Short ? std::string("-") + o.Short + ", " : std::string("    ");
    left += "--" + o.Name + (o.ValueName.empty() ? "" : " " + o.ValueName);
    out << std::left << std::setw(44) << left << " " << o.Help;
    if (o.Default)
    {
      out << " [" << o.Default() << "]";
    }
    out << "\n";
  }
}

bool ParseInt(const std::string& text,
  long long minimum,
  long long maximum,
  long long& value,
  std::string& error)
{
  char* end = nullptr;
  errno = 0;
  value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno == ERANGE)
  {
    error = "not an integer";
    return false;
  }
  if (value < minimum || value > maximum)
  {
    error = "out of range [" + std::to_string(minimum) + ", " + std::to_string(maximum) + "]";
    return false;
  }
  return true;
}

bool ParseDouble(const std::string& text,
  double minimum,
  double maximum,
  double& value,
  std::string& error)
{
  char* end = nullptr;
  errno = 0;
  value = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(value))
  {
    error = "not a finite number";
    return false;
  }
  if (value < minimum || value > maximum)
  {
    std::ostringstream range;
    range << "out of range [" << minimum << ", " << maximum << "]";
    error = range.str();
    return false;
  }
  return true;
}

bool ParseBool(const std::string& text, bool& value, std::string& error)
{
  if (text == "1" || text == "on" || text == "true" || text == "yes")
  {
    value = true;
    return true;
  }
  if (text == "0" || text == "off" || text == "false" || text == "no")
  {
    value = false;
    return true;
  }
  error = "expected on/off, true/false, yes/no or 1/0";
  return false;
}
} // namespace voxeltet
