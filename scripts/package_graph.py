#!/usr/bin/env python3
"""The workspace's package graph, read from the src/*/package.xml files: which package depends on
which (workspace packages only). Prints it as a mermaid flowchart, the block ARCHITECTURE.md holds
between its package-graph markers (src/hand_teleop_system_tests/unit/test_package_graph.py checks
they are equal and that the graph has no cycle).
Usage: scripts/package_graph.py [--check | --write]
  (no option: print the block; --check: exit 1 if ARCHITECTURE.md differs; --write: update it)
"""

import glob
import os
import sys
import xml.etree.ElementTree as ET

WS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOC = os.path.join(WS, 'ARCHITECTURE.md')
BEGIN = '<!-- package-graph:begin (scripts/package_graph.py --write) -->'
END = '<!-- package-graph:end -->'
RUN_TAGS = ('depend', 'build_depend', 'build_export_depend', 'exec_depend', 'run_depend', 'buildtool_depend')
TEST_TAGS = ('test_depend',)


def manifests(ws=WS):
    """{package name: parsed package.xml root} of every package under src/."""
    out = {}
    for path in sorted(glob.glob(os.path.join(ws, 'src', '*', 'package.xml'))):
        root = ET.parse(path).getroot()
        out[root.findtext('name').strip()] = root
    return out


def edges(ws=WS):
    """{(package, dependency): 'run' | 'test'} between workspace packages; 'test' only when the
    dependency is declared for the tests alone."""
    pkgs = manifests(ws)
    out = {}
    for name, root in pkgs.items():
        for tags, kind in ((TEST_TAGS, 'test'), (RUN_TAGS, 'run')):  # run overrides test
            for tag in tags:
                for el in root.findall(tag):
                    dep = (el.text or '').strip()
                    if dep in pkgs and dep != name:
                        out[(name, dep)] = kind
    return out


def cycles(graph_edges):
    """Dependency cycles (lists of package names) in the given edges; [] when there are none."""
    adj = {}
    for a, b in graph_edges:
        adj.setdefault(a, set()).add(b)
    found, state = [], {}

    def visit(n, path):
        state[n] = 'open'
        for m in sorted(adj.get(n, ())):
            if state.get(m) == 'open':
                found.append(path[path.index(m) :] + [m])
            elif m not in state:
                visit(m, path + [m])
        state[n] = 'done'

    for n in sorted(adj):
        if n not in state:
            visit(n, [n])
    return found


def render(ws=WS):
    """The mermaid block: `A --> B` A needs B to build or run, `A -.-> B` only for its tests."""
    pkgs = manifests(ws)
    lines = ['```mermaid', 'flowchart TD']
    deps = edges(ws)
    lonely = sorted(set(pkgs) - {p for e in deps for p in e})
    lines += [f'  {p}' for p in lonely]
    for (a, b), kind in sorted(deps.items()):
        lines.append(f'  {a} {"-->" if kind == "run" else "-.->"} {b}')
    lines.append('```')
    return '\n'.join(lines) + '\n'


def documented(doc=DOC):
    """The block ARCHITECTURE.md holds between the markers (None if the markers are missing)."""
    with open(doc) as f:
        text = f.read()
    if BEGIN not in text or END not in text:
        return None
    return text.split(BEGIN, 1)[1].split(END, 1)[0].lstrip('\n')


def write(doc=DOC):
    with open(doc) as f:
        text = f.read()
    head, rest = text.split(BEGIN, 1)
    tail = rest.split(END, 1)[1]
    with open(doc, 'w') as f:
        f.write(head + BEGIN + '\n' + render() + END + tail)


def main():
    if '--write' in sys.argv:
        write()
        print(f'updated the package graph in {os.path.relpath(DOC, WS)}')
    elif '--check' in sys.argv:
        if documented() != render():
            print('ARCHITECTURE.md: the package graph is out of date: run scripts/package_graph.py --write')
            return 1
    else:
        sys.stdout.write(render())
    loops = cycles(edges())
    for c in loops:
        print('cycle: ' + ' -> '.join(c), file=sys.stderr)
    return 1 if loops else 0


if __name__ == '__main__':
    sys.exit(main())
