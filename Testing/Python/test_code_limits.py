"""The code limits of the standards, on the sources:
- no file in Filters/ over 800 lines;
- no function in Filters/, Tools/ or Benchmarks/ whose body (opening to closing brace) is over
  80 lines; a lambda or a local class counts toward the function around it, a function defined
  in a class body (headers) is a function, a constructor's member initialisers are not its body;
- no `#pragma omp` in Filters/ outside Common/Parallel.h (threads go through its helpers);
- every source file in Filters/Core/ opens with a comment (what it is for, or its map);
- every "Algorithm.md section N" cited in Filters/, Tools/, Testing/, Plugin/, Benchmarks/ and
  the documents names a numbered heading of Documentation/Algorithm.md.
The function finder is first checked on synthetic sources (it must find an 81-line function,
see through initialiser braces, lambdas and class bodies), then run on the tree. Every
violation is listed, then the test fails.
"""
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from voxeltet_testing import check, finish  # noqa: E402

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MAX_FILE_LINES = 800
MAX_FUNCTION_LINES = 80
CXX = (".cxx", ".h", ".txx", ".cpp", ".hpp")


def strip_code(text):
    """The source with comments, string and character literals and preprocessor lines blanked
    (newlines kept, so line numbers stay)."""
    out = []
    i, n = 0, len(text)
    line_start = True
    while i < n:
        c = text[i]
        if line_start and c == "#" or (line_start and c in " \t" and
                                       re.match(r"[ \t]*#", text[i:i + 200])):
            # A preprocessor line, with its continuations.
            while i < n and text[i] != "\n":
                if text[i] == "\\" and i + 1 < n and text[i + 1] == "\n":
                    out.append("\n")
                    i += 2
                    continue
                i += 1
            continue
        if text.startswith("//", i):
            while i < n and text[i] != "\n":
                i += 1
            continue
        if text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            out.append("\n" * text.count("\n", i, end))
            i = end
            continue
        raw = re.match(r'R"([^(\s]*)\(', text[i:i + 40])
        if raw and (i == 0 or not (text[i - 1].isalnum() or text[i - 1] == "_")):
            end = text.find(")" + raw.group(1) + '"', i)
            end = n if end < 0 else end + len(raw.group(1)) + 2
            out.append('""' + "\n" * text.count("\n", i, end))
            i = end
            continue
        if c in "\"'":
            # A digit separator (1'000) is not a character literal.
            if c == "'" and i > 0 and text[i - 1].isalnum() and i + 1 < n and text[i + 1].isalnum():
                out.append(c)
                i += 1
                continue
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
            line_start = False
            continue
        out.append(c)
        if c == "\n":
            line_start = True
        elif c not in " \t":
            line_start = False
        i += 1
    return "".join(out)


def depth0(head):
    """The head without what is inside (), [] or <> of a template header."""
    head = re.sub(r"\btemplate\s*<", "template<", head)
    out, depth = [], 0
    for ch in head:
        if ch in "([":
            depth += 1
            if depth == 1:
                out.append(ch)
        elif ch in ")]":
            depth = max(0, depth - 1)
            if depth == 0:
                out.append(ch)
        elif depth == 0:
            out.append(ch)
    return "".join(out)


def classify(head):
    """What a brace at namespace or class scope opens, from the text before it (back to the
    previous ';', '{' or '}'): namespace, class, function or data."""
    flat = " ".join(depth0(head).split())
    flat = re.sub(r"\boperator\s*(\(\)|[^\s(]+)\s*\(", "operator(", flat)
    flat = re.sub(r"^template<.*?>\s*", "", flat)  # template <class T = int> ...
    if re.search(r"\bnamespace\b", flat) or re.match(r'extern\s*""', flat):
        return "namespace"
    if re.match(r"((\w+|\[\[.*?\]\])\s+)*(class|struct|union|enum)\b", flat) and \
            "(" not in flat.split(":")[0].replace("alignas(", ""):
        return "class"
    if "=" in flat:
        # `auto f = [..](..) {` is a function at namespace scope; `T table[] = {` is data.
        return "function" if re.search(r"=\s*\[[^\]]*\]", flat) else "data"
    if "(" in flat:
        return "function"
    return "data"


def functions(text):
    """(first line, last line, name) of every function body in a C++ source, 1-based."""
    code = strip_code(text)
    found = []
    stack = []  # kinds of the open braces: namespace, class, function, block, data, init
    head_start = 0
    line = 1
    start_line = None
    for i, ch in enumerate(code):
        if ch == "\n":
            line += 1
        elif ch in ";":
            if not any(k in ("function", "data") for k in stack):
                head_start = i + 1
        elif ch == "{":
            inside = any(k in ("function", "data") for k in stack)
            if inside:
                stack.append("block")
                continue
            head = code[head_start:i]
            # Inside a constructor's initialiser list (`) : A(x), B{ y }`), a brace right
            # after a name or a template argument list is a member initialiser.
            initialisers = re.search(r"\)\s*(noexcept\s*)?:(?!:)", depth0(head))
            after_name = re.search(r"[\w>]\s*$", head) and \
                not re.search(r"\b(const|override|final|noexcept)\s*$", head)
            if initialisers and after_name:
                stack.append("init")
                continue
            kind = classify(head)
            stack.append(kind)
            if kind == "function":
                start_line = line
                name = re.findall(r"([~\w:]+|operator\W*)\s*\(", depth0(head))
                name = name[0] if name else "lambda"  # before the parameters
                if re.search(r"=\s*\[[^\]]*\]", depth0(head)):
                    name = re.findall(r"(\w+)\s*=\s*\[", depth0(head))[-1]
                current = name
            if kind != "init":
                head_start = i + 1
        elif ch == "}":
            if not stack:
                continue
            kind = stack.pop()
            if kind == "function":
                found.append((start_line, line, current))
            if kind != "init" and not any(k in ("function", "data") for k in stack):
                head_start = i + 1
    return found


def long_functions(text, limit=MAX_FUNCTION_LINES):
    return [(a, b - a + 1, name) for a, b, name in functions(text) if b - a + 1 > limit]


# --- The finder on synthetic sources ----------------------------------------------------------
def body(lines):
    return "".join("  x += %d;\n" % k for k in range(lines))


long_fn = "namespace a\n{\nint f(int x)\n{\n" + body(79) + "}\n}\n"  # 81 lines: { + 79 + }
check([n for _, n, _ in long_functions(long_fn)] == [81], "an 81-line function is found")
short_fn = "int f(int x)\n{\n" + body(78) + "}\n"
check(long_functions(short_fn) == [] and len(functions(short_fn)) == 1,
      "an 80-line function passes")
lambda_fn = "void g()\n{\n  auto h = [&](int x)\n  {\n" + body(80) + "  };\n}\n"
check([n for _, n, name in long_functions(lambda_fn) if name == "g"] == [85],
      "a lambda counts toward its enclosing function")
ctor = ("Session::Session(const P& p, int n)\n  : A(p)\n  , Ctx{ p, 1, 2 }\n  , B{ n }\n{\n" +
        body(79) + "}\nint after()\n{\n  return 0;\n}\n")
check([(n, name) for _, n, name in long_functions(ctor)] == [(81, "Session::Session")] and
      [name for _, _, name in functions(ctor)] == ["Session::Session", "after"],
      "a constructor with brace initialisers is one function, the next one is found")
header = ("#pragma once\nclass C : public B\n{\npublic:\n  struct Inner\n  {\n    int v{ 0 };\n"
          "  };\n  int Get() const\n  {\n" + body(80) + "  }\n  int Set(int)\n  {\n    return 1;\n"
          "  }\n};\n")
check([(n, name) for _, n, name in long_functions(header)] == [(82, "Get")] and
      [name for _, _, name in functions(header)] == ["Get", "Set"],
      "functions defined in a class body are found, members initialised in place are not")
tricky = ('constexpr int Table[3][2] = { { 1, 2 }, { 3, 4 }, { 5, 6 } };\n'
          'const char* s = "{ not a brace";\n// { nor this\n/* nor { this */\n'
          'bool operator==(const A& a, const B& b)\n{\n  return a.x == \'{\';\n}\n'
          'template<typename T = int>\nT Twice(T x) noexcept\n{\n  return 2 * x;\n}\n'
          'extern "C"\n{\nint c_function(void)\n{\n  return 0;\n}\n}\n')
check([name for _, _, name in functions(tricky)] == ["operator==", "Twice", "c_function"],
      "tables, strings, comments, operators, templates and extern \"C\" are read right",
      str(functions(tricky)))


# --- The tree ---------------------------------------------------------------------------------
def sources(*folders, extensions=CXX):
    """The files of the folders (recursively, sorted) with one of the extensions."""
    for folder in folders:
        for root, dirs, files in os.walk(os.path.join(SOURCE, folder)):
            dirs.sort()
            for f in sorted(files):
                if f.endswith(extensions):
                    yield os.path.join(root, f)


def rel(path):
    return os.path.relpath(path, SOURCE)


def file_violations(name, text):
    """The limits broken by one source of Filters/ (name: its path in the repository)."""
    found = []
    lines = text.count("\n") + (0 if text.endswith("\n") else 1)
    if lines > MAX_FILE_LINES:
        found.append("%s: %d lines (at most %d)" % (name, lines, MAX_FILE_LINES))
    for first, length, function in long_functions(text):
        found.append("%s:%d: function %s is %d lines (at most %d)"
                     % (name, first, function, length, MAX_FUNCTION_LINES))
    if name.startswith("Filters/Core/") and not re.match(r"\s*(//|/\*)", text):
        found.append("%s: does not open with a comment saying what it is for" % name)
    if not name.endswith("Common/Parallel.h"):
        for k, line in enumerate(text.split("\n"), 1):
            if re.match(r"\s*#\s*pragma\s+omp\b", line):
                found.append("%s:%d: #pragma omp outside Common/Parallel.h" % (name, k))
    return found


long_file = "".join("int v%d = %d;\n" % (k, k) for k in range(801))
omp = "void f(int n)\n{\n#pragma omp parallel for\n  for (int i = 0; i < n; ++i)\n    g(i);\n}\n"
check(len(file_violations("Filters/X.cxx", long_file)) == 1 and
      len(file_violations("Filters/X.cxx", omp)) == 1 and
      file_violations("Filters/Core/Common/Parallel.h", "// the helpers\n" + omp) == [] and
      len(file_violations("Filters/X.cxx", long_fn)) == 1 and
      len(file_violations("Filters/Core/X.cxx", "#include <a>\n")) == 1 and
      file_violations("Filters/Core/X.cxx", "// what it is for\n#include <a>\n") == [],
      "an 801-line file, a #pragma omp outside Parallel.h, a long function and a core file "
      "without an opening comment are violations")

violations = []
checked = 0
for path in sources("Filters"):
    text = open(path, encoding="utf-8").read()
    violations += file_violations(rel(path).replace(os.sep, "/"), text)
    checked += 1
check(checked >= 80, "%d sources of Filters/ read" % checked)
# The command-line tool and the benchmarks keep the function limit too (their files may be
# longer: the option tables, the case lists).
for folder, least in (("Tools", 20), ("Benchmarks", 15)):
    count = 0
    for path in sources(folder):
        text = open(path, encoding="utf-8").read()
        for first, length, function in long_functions(text):
            violations.append("%s:%d: function %s is %d lines (at most %d)"
                              % (rel(path).replace(os.sep, "/"), first, function, length,
                                 MAX_FUNCTION_LINES))
        count += 1
    check(count >= least, "%d sources of %s/ read" % (count, folder))

# Cited sections of Documentation/Algorithm.md exist (numbered headings: "## 5." "### 5.1").
algorithm = open(os.path.join(SOURCE, "Documentation", "Algorithm.md"), encoding="utf-8").read()
sections = set(re.findall(r"^#+\s+(\d+(?:\.\d+)*)\.?\s", algorithm, re.M))
check({"1", "5", "5.1"} <= sections,
      "Algorithm.md has the numbered sections %s" % ", ".join(sorted(sections)))
# "Algorithm.md section 5", "Algorithm.md sections 3 and 4", across a comment's line break too.
CITE = re.compile(r"Algorithm\.md(?:\s|/|\*|#|,)*sections?\s+((?:\d+(?:\.\d+)*)"
                  r"(?:\s*(?:,|and|to|-)\s*\d+(?:\.\d+)*)*)")


def cited_sections(text):
    """(line, section) of every section number cited in the text."""
    for m in CITE.finditer(text):
        for number in re.findall(r"\d+(?:\.\d+)*", m.group(1)):
            yield text.count("\n", 0, m.start()) + 1, number


check(list(cited_sections("/// see Documentation/Algorithm.md\n/// section 5.1, and Algorithm.md "
                          "sections 3 and 4.")) == [(1, "5.1"), (2, "3"), (2, "4")],
      "citations across a line break and lists of sections are read")
documents = [os.path.join(SOURCE, f) for f in ("README.md", "BENCHMARKS.md")] + \
    [os.path.join(SOURCE, "Documentation", f)
     for f in sorted(os.listdir(os.path.join(SOURCE, "Documentation"))) if f.endswith(".md")]
citations = 0
for path in list(sources("Filters", "Tools", "Testing", "Plugin", "Benchmarks",
                         extensions=CXX + (".py", ".md", ".xml", ".txt"))) + documents:
    if path.endswith("test_code_limits.py"):
        continue  # its own examples
    for line, number in cited_sections(open(path, encoding="utf-8").read()):
        citations += 1
        if number not in sections:
            violations.append("%s:%d: cites Algorithm.md section %s, which it does not have"
                              % (rel(path), line, number))
check(citations >= 30, "%d citations of Algorithm.md sections read" % citations)

for v in violations:
    print("violation: " + v, flush=True)
check(not violations, "%d violations of the code limits" % len(violations))
finish()
