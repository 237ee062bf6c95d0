"""Numeric checks of the CLI tests, all run by one Python process (its start-up is slow on a loaded
machine, so a test queues its checks and runs them at the end).

Usage: python3 numeric_checks.py CHECKS. Each line of CHECKS is EXPR<TAB>MESSAGE; EXPR is a Python
expression that must be true, evaluated with the helpers below. Every failing check is printed
with its message (an expression that raises counts as failing); the exit status is 1 if any
failed, 2 if there were none at all (a test that checks nothing is broken).

Helpers: rows(f), the samples of a trajectory CSV as dicts of floats ('demo' kept as a string);
quat(r), the orientation (w, x, y, z) of such a sample; dist(q1, q2), the distance of Eq. 9 in
rad; doc(f), the JSON document of file f; dmp(f, i), its i-th DMP.
"""
import csv
import functools
import json
import math
import sys


@functools.lru_cache(maxsize=None)
def rows(f):
    with open(f) as text:
        lines = [line for line in text if not line.startswith('#')]
    return [{k: (v if k == 'demo' else float(v)) for k, v in r.items()}
            for r in csv.DictReader(lines)]


def quat(r):
    return (r['qw'], r['qx'], r['qy'], r['qz'])


def dist(a, b):
    dot = abs(sum(x * y for x, y in zip(a, b)))
    dot /= math.sqrt(sum(x * x for x in a) * sum(y * y for y in b))
    return 2 * math.acos(min(1.0, dot))


@functools.lru_cache(maxsize=None)
def doc(f):
    with open(f) as text:
        return json.load(text)


def dmp(f, i=0):
    return doc(f)['dmps'][i]


def main(path):
    with open(path) as text:
        checks = [line.rstrip('\n').split('\t', 1) for line in text if line.strip()]
    if not checks:
        print('FAIL: no checks were queued', file=sys.stderr)
        return 2
    failed = 0
    for expr, message in checks:
        try:
            ok = eval(expr)
        except Exception as e:  # a check that cannot be evaluated has failed
            ok, message = False, f'{message} ({e!r})'
        if not ok:
            failed += 1
            print(f'FAIL: {message}', file=sys.stderr)
    return 1 if failed else 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1]))
