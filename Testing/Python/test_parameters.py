"""One source per parameter: every property of every plugin XML (Plugin/*.xml) against the
filter object, the command-line tool and the user guide's section 6.

For each filter parameter (the XML properties of the four filters, inputs excepted):
- the XML default_values is the default of a fresh filter object (Get<Name>());
- the XML range domain is the filter's clamp range, found by Set<Name>(+-huge) and read back
  (a bound that is the type's limit counts as "none": an XML domain may leave it out);
- `voxeltet --help` has the option (kebab-case of the name, or the option whose help says
  "(filter property <Name>)") with the same default, and the tool rejects exactly the values
  the filter clamps (the bounds read from its "out of range" message);
- options of several filters share one name only when they are the same parameter (same
  property name, default and range); every option of a stage's section is a property of it;
- Documentation/UserGuide.md section 6 has a row `Name` with the same CLI option, default and
  range, in the filter's table.
Documentation/Examples/mesh_volume.py calls every Set<Name> (it says it sets every parameter).
Property groups and visibility decorators must name properties of their proxy, and every
property of a plugin proxy sits in exactly one labelled group. The VoxelTet
Mesher's exposed properties must exist in the filters it drives and have a row in
the guide's Mesher table. All drifts are listed at once, then the test fails.
"""
import os
import re
import sys
import xml.etree.ElementTree as ET

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from voxeltet_testing import STAGES, check, finish, run_cli, stage_classes  # noqa: E402

import voxeltet  # noqa: E402

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
PLUGIN = os.path.join(SOURCE, "Plugin")
GUIDE = os.path.join(SOURCE, "Documentation", "UserGuide.md")
INT_MIN, INT_MAX = -2 ** 31, 2 ** 31 - 1
# The label array is one CLI option for every stage (SetInputArrayToProcess, or the optimizer's
# LabelArrayName, which falls back to it): --label-array.
LABEL_PROPERTIES = {"LabelArray", "LabelArrayName"}

drifts = []


def drift(message):
    print("drift: " + message, flush=True)
    drifts.append(message)


def kebab(camel):
    return re.sub(r"(?<=[a-z0-9])(?=[A-Z])", "-", camel).lower()


def unbounded(value, integer):
    """None for a bound at (or beyond) its type's limit: no bound."""
    if value is None:
        return None
    if integer:
        return None if value >= INT_MAX or value <= INT_MIN else int(value)
    return None if abs(value) >= 1e299 else float(value)  # VTK_DOUBLE_MAX is 1e299


def same(a, b):
    if a is None or b is None:
        return a is None and b is None
    return abs(float(a) - float(b)) <= 1e-5 * max(1.0, abs(float(a)), abs(float(b)))


def show(bounds):
    return "[%s, %s]" % tuple("none" if b is None else repr(b) for b in bounds)


# --- The XML properties --------------------------------------------------------------------
class Property:
    def __init__(self, proxy, cls, element):
        self.proxy, self.cls, self.name = proxy, cls, element.get("name")
        # IntVectorProperty (int), IdTypeVectorProperty (64-bit: long long), DoubleVectorProperty,
        # StringVectorProperty
        self.kind = element.tag
        self.command = element.get("command")
        self.default = element.get("default_values")
        self.boolean = element.find("BooleanDomain") is not None
        self.integer = self.kind in ("IntVectorProperty", "IdTypeVectorProperty")
        self.xml_range = None
        domain = element.find("IntRangeDomain")
        if domain is None:
            domain = element.find("DoubleRangeDomain")
        if domain is not None:
            self.xml_range = tuple(
                unbounded(float(domain.get(k)), self.integer) if domain.get(k) is not None
                else None for k in ("min", "max"))
        enum = element.find("EnumerationDomain")
        if enum is not None:
            values = [int(e.get("value")) for e in enum.findall("Entry")]
            self.xml_range = (min(values), max(values))
        self.numeric = self.kind in ("IntVectorProperty", "IdTypeVectorProperty",
                                     "DoubleVectorProperty") and not self.boolean


properties = []
for cls, proxy in STAGES:
    root = ET.parse(os.path.join(PLUGIN, proxy + ".xml")).getroot()
    source = root.find(".//SourceProxy[@name='%s']" % proxy)
    check(source is not None and source.get("class") == cls,
          "%s.xml is the %s proxy" % (proxy, cls))
    for element in source:
        if element.tag.endswith("VectorProperty"):
            properties.append(Property(proxy, cls, element))
    # Property groups and visibility decorators name properties of this proxy.
    own = {e.get("name") for e in source if e.tag.endswith("Property")}
    referenced = [e.get("name") for e in source.findall("PropertyGroup/Property")] + \
        [e.get("property") for e in source.findall(".//PropertyWidgetDecorator")]
    for name in referenced:
        if name not in own:
            drift("%s: a property group or decorator names %s, no property of it" % (proxy, name))
check(len(properties) >= 40, "%d filter properties in the plugin XMLs" % len(properties))


# --- Property groups: every property of every plugin proxy sits in exactly one group ---------
grouped_proxies = 0
for xml in sorted(f for f in os.listdir(PLUGIN) if f.endswith(".xml")):
    for source in ET.parse(os.path.join(PLUGIN, xml)).getroot().iter("SourceProxy"):
        name = source.get("name")
        props = [e.get("name") for e in source
                 if e.tag.endswith("VectorProperty") or e.tag == "ProxyProperty"]
        if not props:
            continue
        grouped_proxies += 1
        groups = source.findall("PropertyGroup")
        for g in groups:
            if not g.get("label"):
                drift("%s: a property group without a label" % name)
        membership = [e.get("name") for g in groups for e in g.findall("Property")]
        for prop in props:
            count = membership.count(prop)
            if count != 1:
                drift("%s: property %s is in %d property groups, not 1" % (name, prop, count))
check(grouped_proxies >= 5, "%d plugin proxies checked for property groups" % grouped_proxies)
stage_classes()


# --- The filters ---------------------------------------------------------------------------
def filter_default(p):
    return getattr(getattr(voxeltet, p.cls)(), "Get" + p.name)()


def filter_range(p):
    """The clamp range: Set(+-huge) read back on fresh objects (and Get<Name>Min/MaxValue)."""
    huge = (INT_MIN, INT_MAX) if p.integer else (-sys.float_info.max, sys.float_info.max)
    bounds = []
    for probe in huge:
        f = getattr(voxeltet, p.cls)()
        getattr(f, "Set" + p.name)(probe)
        bounds.append(unbounded(getattr(f, "Get" + p.name)(), p.integer))
    f = getattr(voxeltet, p.cls)()
    if hasattr(f, "Get%sMinValue" % p.name):
        macro = (unbounded(getattr(f, "Get%sMinValue" % p.name)(), p.integer),
                 unbounded(getattr(f, "Get%sMaxValue" % p.name)(), p.integer))
        if not (same(macro[0], bounds[0]) and same(macro[1], bounds[1])):
            drift("%s::%s: Set(+-huge) reads back %s, Min/MaxValue say %s"
                  % (p.cls, p.name, show(bounds), show(macro)))
    return tuple(bounds)


def filter_is_64_bit(p):
    """Whether the filter's Set<Name> keeps a value beyond 32 bits (a long long parameter)."""
    f = getattr(voxeltet, p.cls)()
    try:
        getattr(f, "Set" + p.name)(2 ** 40 + 1)
    except (OverflowError, TypeError, ValueError):
        return False
    return getattr(f, "Get" + p.name)() == 2 ** 40 + 1


# --- The command-line tool -----------------------------------------------------------------
code, out, err = run_cli(["--help"])
check(code == 0, "voxeltet --help exits 0", err)
options = {}  # name -> dict(group, value, default, help)
group = None
for line in out.splitlines():
    header = re.match(r"^(\S.*):$", line)
    if header:
        group = header.group(1)
        continue
    m = re.match(r"^  (?:-\w, |    )--([a-z0-9-]+)(?: (\S+))?\s+(.*)$", line)
    if m and group:
        default = re.search(r"\[([^\]]*)\]$", m.group(3))
        options[m.group(1)] = {"group": group, "value": m.group(2), "help": m.group(3),
                               "default": default.group(1) if default else None}
check(len(options) >= 30, "%d options in voxeltet --help" % len(options))


def stage_of_group(g):
    m = re.search(r"\((vtk\w+)\)$", g)
    return m.group(1) if m else None


def option_classes(name):
    """The filters an option sets: its section's, and those its help names as (also vtkX)."""
    o = options[name]
    found = [stage_of_group(o["group"])] + re.findall(r"\(also (vtk\w+)\)", o["help"])
    return [c for c in found if c]


def option_property(name):
    m = re.search(r"\(filter property (\w+)\)", options[name]["help"])
    return m.group(1) if m else "".join(w.capitalize() for w in name.split("-"))


def cli_option(p):
    if p.name in LABEL_PROPERTIES:
        return "label-array" if "label-array" in options else None
    for name in options:
        if p.cls in option_classes(name) and option_property(name) == p.name:
            return name
    return None


def cli_range(name, p):
    """The bounds the tool accepts: from its 'out of range' message for +-huge values."""
    huge = ("-9223372036854775807", "9223372036854775807") if p.integer else ("-1.7e308", "1.7e308")
    bounds = []
    for side, value in enumerate(huge):
        got, o, e = run_cli(["--%s=%s" % (name, value)], timeout=60)
        m = re.search(r"out of range ([\[(])(\S+), (\S+)\]", e)
        if m:
            bounds.append(unbounded(float(m.group(2 + side)), p.integer))
        elif "no INPUT given" in e:  # the value was accepted
            bounds.append(None)
        else:
            drift("--%s=%s: unexpected answer %r" % (name, value, e.strip()))
            bounds.append("?")
    return tuple(bounds)


def cli_default_matches(shown, value):
    if shown is None:
        return False
    if isinstance(value, bool):
        return shown == ("on" if value else "off")
    if isinstance(value, str) or value is None:
        return shown == (value or "none")
    try:
        return same(float(shown), value)
    except ValueError:
        return False


# --- The user guide --------------------------------------------------------------------------
with open(GUIDE, encoding="utf-8") as f:
    guide = f.read()
section = re.search(r"^## 6\. .*?(?=^## 7\.)", guide, re.S | re.M)
check(section is not None, "the user guide has section 6")
tables = {}  # heading's first word (vtkX or VoxelTet) -> {name: [cells]}
for block in re.split(r"^### ", section.group(0), flags=re.M)[1:]:
    key = block.split()[0]
    rows = {}
    for line in block.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if line.startswith("|") and len(cells) >= 3 and cells[0].startswith("`"):
            for name in re.findall(r"`(\w+)`", cells[0]):
                rows[name] = cells
    tables[key] = rows


def guide_range(text, integer):
    """'a..b', 'any', empty (no range), or bounds '>= a', '> a', '<= b', joined by commas."""
    text = text.strip()
    if text in ("", "any"):
        return (None, None)
    m = re.match(r"^(\S+)\s*\.\.\s*(\S+)$", text)
    if m:
        return (unbounded(float(m.group(1)), integer), unbounded(float(m.group(2)), integer))
    bounds = [None, None]
    for part in text.split(","):
        m = re.match(r"^([<>])=?\s*(\S+)$", part.strip())
        if not m:
            return ("?", "?")
        bounds[0 if m.group(1) == ">" else 1] = unbounded(float(m.group(2)), integer)
    return tuple(bounds)


def guide_default_matches(text, value):
    text = text.strip().strip("`")
    if isinstance(value, bool):
        return text == ("on" if value else "off")
    if isinstance(value, str) or value is None:
        return text == (value or "none")
    try:
        return same(float(text), value)
    except ValueError:
        return False


# --- The walk ----------------------------------------------------------------------------------
used = {}  # CLI option -> [(property, default, range)]
for p in properties:
    what = "%s %s" % (p.proxy, p.name)
    label = p.command == "SetInputArrayToProcess"
    value = None if label else filter_default(p)
    # XML default vs the filter.
    if not label:
        if p.kind == "StringVectorProperty":
            ok = (p.default or "") == (value or "")
        else:
            ok = p.default is not None and same(float(p.default), float(value))
        if not ok:
            drift("%s: XML default %r, filter default %r" % (what, p.default, value))
    # The XML type vs the filter's: a 64-bit parameter (the labels) is an IdTypeVectorProperty,
    # which ParaView passes as vtkIdType (an IntVectorProperty would cut it to 32 bits).
    if p.integer and not p.boolean and not label:
        wide = filter_is_64_bit(p)
        if wide != (p.kind == "IdTypeVectorProperty"):
            drift("%s: the XML has an %s, the filter's Set%s takes %s" % (
                what, p.kind, p.name, "64-bit values" if wide else "32-bit values"))
    # XML range vs the filter's clamp range.
    frange = filter_range(p) if p.numeric and not label else None
    if frange is not None and p.xml_range is not None:
        if not (same(frange[0], p.xml_range[0]) and same(frange[1], p.xml_range[1])):
            drift("%s: XML range %s, filter clamps to %s" % (what, show(p.xml_range), show(frange)))
    elif frange is not None and frange != (None, None) and p.xml_range is None:
        drift("%s: the filter clamps to %s, the XML has no range domain" % (what, show(frange)))
    # The CLI option.
    name = cli_option(p)
    if name is None:
        drift("%s: no voxeltet option (expected --%s)" % (what, kebab(p.name)))
    elif not label:
        if not cli_default_matches(options[name]["default"], value):
            drift("%s: --%s shows [%s], the filter's default is %r"
                  % (what, name, options[name]["default"], value))
        crange = cli_range(name, p) if frange is not None else None
        if crange is not None and not (same(crange[0], frange[0]) and same(crange[1], frange[1])):
            drift("%s: --%s accepts %s, the filter clamps to %s"
                  % (what, name, show(crange), show(frange)))
        used.setdefault(name, []).append((p, value, frange))
    # The user guide's row.
    row = tables.get(p.cls, {}).get(p.name)
    if row is None:
        drift("%s: no row `%s` in the user guide's %s table" % (what, p.name, p.cls))
        continue
    if len(row) < 5:
        drift("%s: the guide's row has %d cells, not 5" % (what, len(row)))
        continue
    if name is not None and ("`--%s`" % name) not in row[1]:
        drift("%s: the guide names the CLI option %r, the tool has --%s" % (what, row[1], name))
    if not label and not guide_default_matches(row[2], value):
        drift("%s: the guide's default %r, the filter's %r" % (what, row[2], value))
    expected = frange or (None, None)  # booleans, strings and the label array: no range
    grange = guide_range(row[3], p.integer)
    if not (same(grange[0], expected[0]) and same(grange[1], expected[1])):
        drift("%s: the guide's range %r, the filter clamps to %s" % (what, row[3], show(expected)))

# One name, one parameter.
for name, users in used.items():
    first = users[0]
    for p, value, frange in users[1:]:
        if p.name != first[0].name or not same(float(value), float(first[1])) or \
                (frange or (None, None)) != (first[2] or (None, None)):
            drift("--%s sets %s %s (default %r, %s) and %s %s (default %r, %s): two parameters,"
                  " one name" % (name, first[0].cls, first[0].name, first[1],
                                 show(first[2] or (None, None)), p.cls, p.name, value,
                                 show(frange or (None, None))))
# Every option of a stage's section is a property of that stage.
names = {(p.cls, p.name) for p in properties}
for name, o in options.items():
    for cls in option_classes(name):
        if (cls, option_property(name)) not in names:
            drift("--%s (%s) is no XML property %s of %s" % (name, o["group"],
                                                             option_property(name), cls))

# The example script (Documentation/Examples/mesh_volume.py) says it sets every parameter.
with open(os.path.join(SOURCE, "Documentation", "Examples", "mesh_volume.py")) as f:
    example = f.read()
variables = {"vtkVoxelMedialAxisDensity": "density", "vtkDiscreteCVDClustering": "clustering",
             "vtkCVDDualTetrahedralizer": "dual", "vtkTetFlipOptimizer": "optimizer"}
for p in properties:
    call = "%s.%s(" % (variables[p.cls], p.command)
    if call not in example:
        drift("%s %s: the example script has no %s...)" % (p.proxy, p.name, call))

# The Mesher: exposed properties exist in the filters it drives, and have a guide row.
mesher = ET.parse(os.path.join(PLUGIN, "VoxelTetMesher.xml")).getroot()
compound = mesher.find(".//CompoundSourceProxy")
types = {e.get("compound_name"): e.get("type") for e in compound.findall("Proxy")}
for e in compound.find("ExposedProperties"):
    proxy = types.get(e.get("proxy_name"))
    if not any(p.proxy == proxy and p.name == e.get("name") for p in properties) and \
            e.get("name") != "Input":
        drift("Mesher: %s exposes %s.%s, which does not exist"
              % (e.get("exposed_name"), proxy, e.get("name")))
    if e.get("name") != "Input" and e.get("exposed_name") not in tables.get("VoxelTet", {}):
        drift("Mesher: no row `%s` in the guide's Mesher table" % e.get("exposed_name"))

check(not drifts, "%d properties: XML, filter, CLI and user guide agree" % len(properties),
      "%d drifts:\n  " % len(drifts) + "\n  ".join(drifts))
finish()
