#!/usr/bin/python3
"""Checks docs/cli.md against the `--help` output of the thermomap program.

    check_cli_docs.py THERMOMAP_EXE docs/cli.md

The program's `--help` (CLI11) lists its options and subcommands; every subcommand's
`--help` lists its own, recursively. docs/cli.md has one `## Global options` section for the
options before the subcommand and one `## thermomap <sub> [<subsub>]` section per subcommand
(a section runs to the next `## ` heading). Asserted:

  (a) every subcommand has its section;
  (b) every long flag that `--help` prints for a command appears in its section, in a table
      row, a list item or prose (`--help` itself is left out; `--version` belongs to the
      global section only);
  (c) every flag the document declares in a section (written in backticks at the start of a
      table row, or of a list item) exists in that command's `--help` or among the global
      options, and every `## thermomap X` section names an existing subcommand.

Every mismatch is printed as `FILE: section 'S': message`; the exit status is 1 when there is
any, 0 otherwise (2 when the program or the document cannot be read).
"""

import re
import subprocess
import sys

GLOBAL_SECTION = "Global options"
FLAG = re.compile(r"(?<![\w-])--[A-Za-z0-9][A-Za-z0-9_-]*")
CODE_SPAN = re.compile(r"`([^`]+)`")
HELP_TIMEOUT_S = 60


class HelpError(Exception):
    pass


def run_help(exe, path):
    """The --help text of the command `exe path... --help`."""
    cmd = [exe] + list(path) + ["--help"]
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=HELP_TIMEOUT_S,
                           universal_newlines=True)
    except (OSError, subprocess.TimeoutExpired) as e:
        raise HelpError("cannot run '%s': %s" % (" ".join(cmd), e))
    if p.returncode != 0:
        raise HelpError("'%s' exited with %d: %s" % (" ".join(cmd), p.returncode, p.stderr.strip()))
    return p.stdout


def parse_help(text):
    """(long flags, subcommand names) of one CLI11 help page.

    CLI11 prints sections headed by an unindented line ending in ':' ("Options:",
    "Positionals:", "Subcommands:", or an option group's name). An entry starts two spaces in;
    its first word is the option's names ("-h,--help", "--out", "--x,--no-x{false}") or the
    subcommand's name; the rest of the line (type, default, REQUIRED, Excludes:, the
    description) and continuation lines (indented further) are not names.
    """
    flags, subs = [], []
    section = None
    for line in text.splitlines():
        if not line.strip():
            continue
        if not line.startswith(" "):
            section = line.strip()[:-1] if line.rstrip().endswith(":") else None
            continue
        if section is None or not line.startswith("  ") or line.startswith("   "):
            continue
        first = line.split()[0]
        if section == "Subcommands":
            subs.append(first)
        elif section != "Positionals" and first.startswith("-"):
            for name in first.split(","):
                name = re.sub(r"\{[^}]*\}$", "", name)
                if name.startswith("--"):
                    flags.append(name)
    return flags, subs


def collect_commands(exe):
    """{command path tuple: [long flags]} for the program (path ()) and every subcommand."""
    commands = {}
    pending = [()]
    while pending:
        path = pending.pop(0)
        flags, subs = parse_help(run_help(exe, path))
        commands[path] = flags
        for s in subs:
            if path + (s,) not in commands and path + (s,) not in pending:
                pending.append(path + (s,))
    return commands


def strip_fences(lines):
    """The lines with those inside ``` / ~~~ fences blanked (a heading there is no heading)."""
    out, fence = [], None
    for line in lines:
        m = re.match(r"^\s*(```+|~~~+)", line)
        if m:
            marker = m.group(1)[0] * 3
            if fence is None:
                fence = marker
            elif marker == fence:
                fence = None
            out.append("")
            continue
        out.append("" if fence else line)
    return out


def parse_doc(text):
    """[(title, command path or None, first line number, [lines])] for every `## ` section."""
    sections = []
    lines = text.splitlines()
    for number, (raw, line) in enumerate(zip(lines, strip_fences(lines)), start=1):
        m = re.match(r"^##\s+(.+?)\s*#*\s*$", line)
        if m and not line.startswith("###"):
            title = m.group(1).replace("`", "").strip()
            words = title.split()
            path = tuple(words[1:]) if words and words[0] == "thermomap" else None
            sections.append([title, path, number, []])
        elif sections:
            sections[-1][3].append(raw)
    return sections


def declared_flags(lines):
    """The flags written in backticks at the start of a table row or of a list item."""
    out = []
    for line in strip_fences(lines):
        s = line.strip()
        spans = []
        if s.startswith("|"):
            cells = s.strip("|").split("|")
            first = cells[0].strip() if cells else ""
            if first.startswith("`"):
                spans = CODE_SPAN.findall(first)
        else:
            m = re.match(r"^(?:[-*+]|\d+[.)])\s+(.*)$", s)
            if m:
                # The leading run of code spans: "`--a X`, `--b Y`: ..." or "`--a` / `--b`".
                rest = m.group(1)
                while True:
                    c = re.match(r"^`([^`]+)`\s*(?:,|/|\bor\b|\band\b)?\s*", rest)
                    if not c:
                        break
                    spans.append(c.group(1))
                    rest = rest[c.end():]
        for span in spans:
            out.extend(FLAG.findall(span))
    return out


def mentions(lines, flag):
    pattern = re.compile(r"(?<![\w-])" + re.escape(flag) + r"(?![\w-])")
    return any(pattern.search(line) for line in lines)


def check(exe, doc_path):
    try:
        with open(doc_path, encoding="utf-8") as f:
            doc = f.read()
    except OSError as e:
        print("%s: cannot read: %s" % (doc_path, e))
        return 2
    try:
        commands = collect_commands(exe)
    except HelpError as e:
        print("%s: %s" % (exe, e))
        return 2
    name = doc_path
    problems = []

    def problem(section, message):
        problems.append("%s: section '%s': %s" % (name, section, message))

    sections = parse_doc(doc)
    by_path = {}
    global_lines = None
    for title, path, number, lines in sections:
        key = () if title == GLOBAL_SECTION else path
        if key is None:
            continue
        if key in by_path:
            problem(title, "appears twice (line %d)" % number)
            by_path[key][1].extend(lines)
            continue
        by_path[key] = (title, list(lines))
    if () in by_path:
        global_lines = by_path[()][1]
    global_flags = set(commands[()])

    checked = 0
    for path in sorted(commands):
        title = GLOBAL_SECTION if path == () else "thermomap " + " ".join(path)
        flags = [f for f in commands[path] if f != "--help" and (path == () or f != "--version")]
        checked += len(flags)
        if path not in by_path:
            problems.append("%s: no section '## %s' for `thermomap%s`" %
                            (name, title, "".join(" " + w for w in path) or " (options before the subcommand)"))
            continue
        lines = by_path[path][1]
        for f in flags:
            if not mentions(lines, f):
                problem(title, "flag %s is in `%s --help` but not in the section" %
                        (f, " ".join(("thermomap",) + path)))

    for path, (title, lines) in sorted(by_path.items()):
        if path not in commands:
            problem(title, "`thermomap %s` is not a subcommand of the program" % " ".join(path))
            continue
        known = set(commands[path]) | global_flags
        seen = set()
        for f in declared_flags(lines):
            if f in seen:
                continue
            seen.add(f)
            if f not in known and f != "--help":
                problem(title, "flag %s is declared but `%s --help` has no such flag" %
                        (f, " ".join(("thermomap",) + path)))

    for p in problems:
        print(p)
    print("check_cli_docs: %d commands (the program and %d subcommands), %d flags, %d sections; %d mismatches" %
          (len(commands), len(commands) - 1, checked, len(by_path), len(problems)))
    return 1 if problems else 0


def main():
    if len(sys.argv) != 3:
        print("usage: check_cli_docs.py THERMOMAP_EXE docs/cli.md", file=sys.stderr)
        return 2
    return check(sys.argv[1], sys.argv[2])


if __name__ == "__main__":
    sys.exit(main())
