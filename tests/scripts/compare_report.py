#!/usr/bin/env python3
"""Compares a committed generated report with a fresh one: the text between numbers must be the
same and every number must agree to within 1.2e-3 of its size (one unit in the fourth
significant figure, so that a last digit rounded the other way on another machine passes while
any change of a model, a road or a rating fails). Usage: compare_report.py COMMITTED FRESH.
Prints the first differences and exits 1 when they differ."""
import re
import sys

NUMBER = re.compile(r"[-−]?\d+(?:\.\d+)?(?:e[+-]?\d+)?")


def split(text):
    parts = NUMBER.split(text)
    nums = [float(n.replace("−", "-")) for n in NUMBER.findall(text)]
    return parts, nums


def main():
    committed, fresh = (open(p, encoding="utf-8").read() for p in sys.argv[1:3])
    a_lines, b_lines = committed.splitlines(), fresh.splitlines()
    bad = []
    if len(a_lines) != len(b_lines):
        bad.append("%d lines committed, %d generated" % (len(a_lines), len(b_lines)))
    for i, (a, b) in enumerate(zip(a_lines, b_lines), 1):
        (pa, na), (pb, nb) = split(a), split(b)
        if pa != pb or len(na) != len(nb):
            bad.append("line %d: text differs\n  committed: %s\n  generated: %s" % (i, a, b))
            continue
        for x, y in zip(na, nb):
            if abs(x - y) > 1.2e-3 * max(abs(x), abs(y)):
                bad.append("line %d: %s against %s\n  committed: %s\n  generated: %s" %
                           (i, x, y, a[:300], b[:300]))
                break
    for b in bad[:10]:
        print(b)
    if bad:
        print("%d line(s) differ" % len(bad))
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
