#!/usr/bin/env python3
"""Summarise every JUnit XML file under a results directory (pytest, gtest, rostest).

Prints the failing/erroring/skipped cases and a final line "N passed, N failed, N skipped".
Exit status 1 if any test failed, errored or was skipped, if no test ran at all, or if an
--extra check (name=0|1) failed. --part SUBDIR=LABEL also prints the counts of that subdirectory
(e.g. the fresh-machine check's inner suite); they are part of the total. rostest reports a node
that died before its test ran as an error or failure of the test case, so it is caught here too.
"""

import argparse
import glob
import os
import sys
import xml.etree.ElementTree as ET


def cases(path):
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        yield (os.path.basename(path), 'error', f'unreadable result file: {e}')
        return
    suites = [root] if root.tag == 'testsuite' else root.iter('testsuite')
    for suite in suites:
        found = False
        for case in suite.iter('testcase'):
            found = True
            name = f"{case.get('classname', '')}.{case.get('name', '')}".strip('.')
            if case.find('failure') is not None:
                el = case.find('failure')
                yield (name, 'failed', (el.get('message') or el.text or '').strip()[:300])
            elif case.find('error') is not None:
                el = case.find('error')
                yield (name, 'error', (el.get('message') or el.text or '').strip()[:300])
            elif case.find('skipped') is not None:
                yield (name, 'skipped', (case.find('skipped').get('message') or '')[:300])
            else:
                yield (name, 'passed', '')
        # A suite that reports errors without any testcase (e.g. a test node that never started).
        if not found and int(suite.get('errors', 0) or 0) + int(suite.get('failures', 0) or 0) > 0:
            yield (suite.get('name', path), 'error', 'suite reported errors without test cases')


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument('results')
    ap.add_argument('--extra', action='append', default=[], help='name=1 (ok) or name=0 (failed)')
    ap.add_argument('--part', action='append', default=[], help='SUBDIR=LABEL: print its counts too')
    args = ap.parse_args()
    counts = {'passed': 0, 'failed': 0, 'error': 0, 'skipped': 0}
    parts = {sub: dict(counts) for sub, _, _ in (p.partition('=') for p in args.part)}
    for path in sorted(glob.glob(os.path.join(args.results, '**', '*.xml'), recursive=True)):
        sub = os.path.relpath(path, args.results).split(os.sep)[0]
        for name, verdict, text in cases(path):
            counts[verdict] += 1
            if sub in parts:
                parts[sub][verdict] += 1
            if verdict != 'passed':
                print(f'  {verdict.upper():8s} {name} ({os.path.relpath(path, args.results)}) {text}')
    for extra in args.extra:
        name, _, ok = extra.partition('=')
        counts['passed' if ok == '1' else 'failed'] += 1
        if ok != '1':
            print(f'  FAILED   {name}')
    for sub, _, label in (p.partition('=') for p in args.part):
        c = parts[sub]
        if sum(c.values()):
            print(
                f"  {sub}/ ({label}): {c['passed']} passed, {c['failed'] + c['error']} failed, "
                f"{c['skipped']} skipped (included below)"
            )
    failed = counts['failed'] + counts['error']
    print(f"{counts['passed']} passed, {failed} failed, {counts['skipped']} skipped")
    ran = counts['passed'] + failed
    sys.exit(1 if failed or counts['skipped'] or ran == 0 else 0)


if __name__ == '__main__':
    main()
