#!/usr/bin/env python3
"""The longest functions of the crate (lines from `fn` to its closing brace).

  scripts/longest-functions.py [N] [SRC]   the N (default 10) longest under SRC (default src/)
"""
import os, re, sys

n = int(sys.argv[1]) if len(sys.argv) > 1 else 10
root = sys.argv[2] if len(sys.argv) > 2 else os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'src')
rows = []
for dp, _, fs in os.walk(root):
    for f in fs:
        if not f.endswith('.rs'):
            continue
        p = os.path.join(dp, f)
        lines = open(p).read().split('\n')
        for i, l in enumerate(lines):
            m = re.match(r'^(\s*)(pub(\([a-z]+\))? )?(const )?(async )?fn (\w+)', l)
            if not m or l.rstrip().endswith(';'):
                continue
            ind = m.group(1)
            for j in range(i + 1, len(lines)):
                if lines[j] == ind + '}':
                    rows.append((j - i + 1, os.path.relpath(p, os.path.join(root, '..')), i + 1, m.group(6)))
                    break
rows.sort(reverse=True)
for length, path, line, name in rows[:n]:
    print(f'{length:5d}  {path}:{line}  {name}')
