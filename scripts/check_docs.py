#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""Checks that the documents match the code:

  params  every ~parameter mapping_node reads (src/ros/node_options.cpp) has
          one row in README.md's parameter table (a table whose header's first
          cell is "parameter"), and every row names a parameter the node reads;
  links   every relative link of README.md, docs/*.md and hw/README.md points
          to a file of the repository, and an anchor (#...) to a heading of
          the file it names.

Usage: python3 scripts/check_docs.py [--root DIR] [--junit FILE]
Exit code 0 when both pass, 1 otherwise (each problem printed)."""
import argparse
import glob
import os
import re
import sys
import time
from xml.sax.saxutils import escape, quoteattr

# ReadDouble(pnh, "name", ...), ReadFrame(...), ReadOption(...), ...
READ_CALL = re.compile(r'Read(?:Double|Float|Int|Bool|String|Option|Frame)\(\s*pnh\s*,\s*"([a-z0-9_]+)"')
# pnh.hasParam("name") / pnh.getParam("name", ...) read directly
DIRECT_CALL = re.compile(r'pnh\.(?:hasParam|getParam)\(\s*"([a-z0-9_]+)"')
# {"name", &ParamBlock::member}: the thresholds read in a loop
FIELD_ENTRY = re.compile(r'\{\s*"([a-z0-9_]+)"\s*,\s*&ParamBlock::')
# | `~name` | ... : a row of a parameter table
PARAM_ROW = re.compile(r'^\|\s*`~([a-z0-9_]+)`\s*\|')
# [text](target) and ![alt](target), not inside code spans
LINK = re.compile(r'!?\[[^\]]*\]\(([^)\s]+)(?:\s+"[^"]*")?\)')
HEADING = re.compile(r'^(#{1,6})\s+(.*?)\s*#*\s*$')


def node_parameters(root):
    path = os.path.join(root, "src", "ros", "node_options.cpp")
    with open(path, encoding="utf-8") as f:
        text = f.read()
    names = set(READ_CALL.findall(text)) | set(DIRECT_CALL.findall(text)) | set(FIELD_ENTRY.findall(text))
    return names


def readme_parameters(root):
    # Rows of the tables whose header's first cell is "parameter".
    rows = {}
    in_table = previous_was_row = False
    with open(os.path.join(root, "README.md"), encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            is_row = line.startswith("|")
            if is_row and not previous_was_row:
                in_table = line.split("|")[1].strip() == "parameter"
            previous_was_row = is_row
            m = PARAM_ROW.match(line) if in_table else None
            if m:
                rows.setdefault(m.group(1), []).append(number)
    return rows


def check_params(root):
    problems = []
    declared = node_parameters(root)
    if len(declared) < 50:
        problems.append("src/ros/node_options.cpp: found only %d parameters; has the way they "
                        "are read changed? (update scripts/check_docs.py)" % len(declared))
    documented = readme_parameters(root)
    for name in sorted(declared - set(documented)):
        problems.append("README.md: parameter ~%s (read in src/ros/node_options.cpp) has no row "
                        "in the parameter tables" % name)
    for name in sorted(set(documented) - declared):
        problems.append("README.md:%d: parameter ~%s is not read by src/ros/node_options.cpp" %
                        (documented[name][0], name))
    for name, lines in sorted(documented.items()):
        if len(lines) > 1:
            problems.append("README.md: parameter ~%s has %d rows (lines %s)" %
                            (name, len(lines), ", ".join(map(str, lines))))
    return problems, "%d parameters read, %d rows" % (len(declared), len(documented))


def slug(heading):
    # GitHub's anchors: lower case, markup and punctuation dropped, spaces to '-'.
    text = re.sub(r"`|\*|_(?=\W)|(?<=\W)_", "", heading.strip().lower())
    text = re.sub(r"\[([^\]]*)\]\([^)]*\)", r"\1", text)
    text = re.sub(r"[^\w\- ]", "", text)
    return text.replace(" ", "-")


def anchors(path, cache):
    if path not in cache:
        found = set()
        counts = {}
        in_code = False
        with open(path, encoding="utf-8") as f:
            for line in f:
                if line.lstrip().startswith("```"):
                    in_code = not in_code
                    continue
                m = None if in_code else HEADING.match(line)
                if m:
                    base = slug(m.group(2))
                    n = counts.get(base, 0)
                    counts[base] = n + 1
                    found.add(base if n == 0 else "%s-%d" % (base, n))
        cache[path] = found
    return cache[path]


def documents(root):
    files = [os.path.join(root, "README.md"), os.path.join(root, "hw", "README.md")]
    files += sorted(glob.glob(os.path.join(root, "docs", "*.md")))
    return [f for f in files if os.path.exists(f)]


def check_links(root):
    problems = []
    cache = {}
    count = 0
    for doc in documents(root):
        rel_doc = os.path.relpath(doc, root)
        in_code = False
        with open(doc, encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                if line.lstrip().startswith("```"):
                    in_code = not in_code
                    continue
                if in_code:
                    continue
                for target in LINK.findall(re.sub(r"`[^`]*`", "", line)):
                    if re.match(r"^[a-z][a-z0-9+.-]*:", target):
                        continue  # http://, mailto:, ...
                    count += 1
                    file_part, _, anchor = target.partition("#")
                    dest = doc if not file_part else os.path.normpath(
                        os.path.join(os.path.dirname(doc), file_part))
                    if not os.path.exists(dest):
                        problems.append("%s:%d: link %s: %s does not exist" %
                                        (rel_doc, number, target, os.path.relpath(dest, root)))
                        continue
                    if anchor and dest.endswith(".md") and anchor not in anchors(dest, cache):
                        problems.append("%s:%d: link %s: no heading with anchor #%s in %s" %
                                        (rel_doc, number, target, anchor, os.path.relpath(dest, root)))
    return problems, "%d relative links in %d documents" % (count, len(documents(root)))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    ap.add_argument("--junit", default=None, help="write a JUnit result file")
    args = ap.parse_args()
    root = os.path.abspath(args.root)

    cases = []
    for name, check in (("params", check_params), ("links", check_links)):
        start = time.time()
        problems, what = check(root)
        cases.append((name, problems, what, time.time() - start))
        for p in problems:
            print("FAIL %s: %s" % (name, p))
        print("%s: %s, %s" % (name, what, "ok" if not problems else "%d problems" % len(problems)))

    failures = sum(1 for c in cases if c[1])
    if args.junit:
        os.makedirs(os.path.dirname(os.path.abspath(args.junit)), exist_ok=True)
        with open(args.junit, "w", encoding="utf-8") as f:
            f.write('<?xml version="1.0" encoding="UTF-8"?>\n')
            f.write('<testsuite name="docs_check" tests="%d" failures="%d" errors="0">\n' %
                    (len(cases), failures))
            for name, problems, what, seconds in cases:
                f.write('  <testcase classname="docs" name=%s time="%.2f">' % (quoteattr(name), seconds))
                if problems:
                    f.write("<failure message=%s>%s</failure>" %
                            (quoteattr(problems[0][:300]), escape("\n".join(problems))))
                else:
                    f.write("<system-out>%s</system-out>" % escape(what))
                f.write("</testcase>\n")
            f.write("</testsuite>\n")
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
