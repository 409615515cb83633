// Binds a filter parameter to a voxeltet option of the same name in kebab-case
// (NumberOfClusters -> --number-of-clusters). The default shown by --help and the range come
// from the filter object itself (its Get<Name>(), Get<Name>MinValue() and Get<Name>MaxValue()),
// so that the tool can never disagree with the filter.
#pragma once

#include "CommandLine.h"

#include <limits>
#include <sstream>
#include <string>

namespace voxeltet
{
template<typename Get, typename Set>
CommandLineOption IntegerOption(const std::string& group,
  const char* upperCamel,
  char shortName,
  const std::string& help,
  Get get,
  Set set,
  long long minimum,
  long long maximum)
{
  CommandLineOption o;
  o.Name = KebabCase(upperCamel);
  o.Short = shortName;
  o.Group = group;
  o.Help = help;
  o.ValueName = "INT";
  o.Default = [get] { return std::to_string(get()); };
  o.Apply = [set, minimum, maximum](const std::string& text, std::string& error)
  {
    long long value = 0;
    if (!ParseInt(text, minimum, maximum, value, error))
    {
      return false;
    }
    set(value);
    return true;
  };
  return o;
}

template<typename Get, typename Set>
CommandLineOption RealOption(const std::string& group,
  const char* upperCamel,
  const std::string& help,
  Get get,
  Set set,
  double minimum,
  double maximum,
  bool exclusiveMinimum = false)
{
  CommandLineOption o;
  o.Name = KebabCase(upperCamel);
  o.Group = group;
  o.Help = help;
  o.ValueName = "REAL";
  o.Default = [get]
  {
    std::ostringstream s;
    s << get();
    return s.str();
  };
  o.Apply = [set, minimum, maximum, exclusiveMinimum](const std::string& text, std::string& error)
  {
    double value = 0;
    if (!ParseDouble(text,
          exclusiveMinimum ? std::numeric_limits<double>::lowest() : minimum,
          maximum,
          value,
          error))
    {
      if (exclusiveMinimum && error.rfind("out of range", 0) == 0)
      {
        std::ostringstream range; // the range the value must be in, not the parse's
        range << "out of range (" << minimum << ", " << maximum << "]";
        error = range.str();
      }
      return false;
    }
    if (exclusiveMinimum && value <= minimum)
    {
      std::ostringstream range;
      range << "out of range (" << minimum << ", " << maximum << "]: must be > " << minimum;
      error = range.str();
      return false;
    }
    set(value);
    return true;
  };
  return o;
}

template<typename Get, typename Set>
CommandLineOption BoolOption(const std::string& group,
  const char* upperCamel,
  const std::string& help,
  Get get,
  Set set)
{
  CommandLineOption o;
  o.Name = KebabCase(upperCamel);
  o.Group = group;
  o.Help = help;
  o.ValueName = "on|off";
  o.Default = [get] { return std::string(get() ? "on" : "off"); };
  o.Apply = [set](const std::string& text, std::string& error)
  {
    bool value = false;
    if (!ParseBool(text, value, error))
    {
      return false;
    }
    set(value);
    return true;
  };
  return o;
}

template<typename Get, typename Set>
CommandLineOption StringOption(const std::string& group,
  const char* upperCamel,
  const std::string& help,
  Get get,
  Set set)
{
  CommandLineOption o;
  o.Name = KebabCase(upperCamel);
  o.Group = group;
  o.Help = help;
  o.ValueName = "NAME";
  o.Default = [get]
  {
    const char* value = get();
    return std::string(value && *value ? value : "none");
  };
  o.Apply = [set](const std::string& text, std::string&)
  {
    set(text.c_str());
    return true;
  };
  return o;
}
} // namespace voxeltet

/// An integer parameter set with vtkSetClampMacro: the range is the filter's.
#define VOXELTET_CLAMPED_INT_OPTION(cli, group, filter, Name, shortName, help)                     \
  (cli).Add(voxeltet::IntegerOption(                                                               \
    group,                                                                                         \
    #Name,                                                                                         \
    shortName,                                                                                     \
    help,                                                                                          \
    [f = (filter)] { return f->Get##Name(); },                                                     \
    [f = (filter)](long long v) { f->Set##Name(static_cast<decltype(f->Get##Name())>(v)); },       \
    static_cast<long long>((filter)->Get##Name##MinValue()),                                       \
    static_cast<long long>((filter)->Get##Name##MaxValue())))

/// An integer parameter set with vtkSetMacro: any value of its type.
#define VOXELTET_INT_OPTION(cli, group, filter, Name, help)                                        \
  (cli).Add(voxeltet::IntegerOption(                                                               \
    group,                                                                                         \
    #Name,                                                                                         \
    0,                                                                                             \
    help,                                                                                          \
    [f = (filter)] { return f->Get##Name(); },                                                     \
    [f = (filter)](long long v) { f->Set##Name(static_cast<decltype(f->Get##Name())>(v)); },       \
    static_cast<long long>(std::numeric_limits<decltype((filter)->Get##Name())>::lowest()),        \
    static_cast<long long>(std::numeric_limits<decltype((filter)->Get##Name())>::max())))

/// A floating-point parameter set with vtkSetClampMacro.
#define VOXELTET_CLAMPED_REAL_OPTION(cli, group, filter, Name, help)                               \
  (cli).Add(voxeltet::RealOption(                                                                  \
    group,                                                                                         \
    #Name,                                                                                         \
    help,                                                                                          \
    [f = (filter)] { return f->Get##Name(); },                                                     \
    [f = (filter)](double v) { f->Set##Name(v); },                                                 \
    (filter)->Get##Name##MinValue(),                                                               \
    (filter)->Get##Name##MaxValue()))

/// A floating-point parameter set with vtkSetClampMacro, under another option name (two
/// filters have different parameters of the same name: --OptionName in kebab-case sets this
/// one; its help names the filter property).
#define VOXELTET_CLAMPED_REAL_OPTION_AS(cli, group, filter, Name, OptionName, help)                \
  (cli).Add(voxeltet::RealOption(                                                                  \
    group,                                                                                         \
    #OptionName,                                                                                   \
    std::string(help) + " (filter property " #Name ")",                                            \
    [f = (filter)] { return f->Get##Name(); },                                                     \
    [f = (filter)](double v) { f->Set##Name(v); },                                                 \
    (filter)->Get##Name##MinValue(),                                                               \
    (filter)->Get##Name##MaxValue()))

/// A floating-point parameter set with vtkSetClampMacro whose lower bound is not a valid
/// value (the Gradation K: h grows by at most K per unit length, K = 0 has no solution).
#define VOXELTET_POSITIVE_REAL_OPTION(cli, group, filter, Name, help)                              \
  (cli).Add(voxeltet::RealOption(                                                                  \
    group,                                                                                         \
    #Name,                                                                                         \
    help,                                                                                          \
    [f = (filter)] { return f->Get##Name(); },                                                     \
    [f = (filter)](double v) { f->Set##Name(v); },                                                 \
    (filter)->Get##Name##MinValue(),                                                               \
    (filter)->Get##Name##MaxValue(),                                                               \
    true))

/// A floating-point parameter set with vtkSetMacro.
#define VOXELTET_REAL_OPTION(cli, group, filter, Name, help)                                       \
  (cli).Add(voxeltet::RealOption(                                                                  \
    group,                                                                                         \
    #Name,                                                                                         \
    help,                                                                                          \
    [f = (filter)] { return f->Get##Name(); },                                                     \
    [f = (filter)](double v) { f->Set##Name(v); },                                                 \
    std::numeric_limits<double>::lowest(),                                                         \
    std::numeric_limits<double>::max()))

#define VOXELTET_BOOL_OPTION(cli, group, filter, Name, help)                                       \
  (cli).Add(voxeltet::BoolOption(                                                                  \
    group,                                                                                         \
    #Name,                                                                                         \
    help,                                                                                          \
    [f = (filter)] { return static_cast<bool>(f->Get##Name()); },                                  \
    [f = (filter)](bool v) { f->Set##Name(v); }))

#define VOXELTET_STRING_OPTION(cli, group, filter, Name, help)                                     \
  (cli).Add(voxeltet::StringOption(                                                                \
    group,                                                                                         \
    #Name,                                                                                         \
    help,                                                                                          \
    [f = (filter)] { return f->Get##Name(); },                                                     \
    [f = (filter)](const char* v) { f->Set##Name(v); }))
