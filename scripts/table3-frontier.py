#!/usr/bin/env python3
"""What reaching each Table III cell costs, over the evaluations of
`scripts/table3-search.py` (issue 18).

  scripts/table3-frontier.py LOG [LOG ...]

For every cell the paper fills: in how many evaluations the bundled start
put it within 25 % of the paper (or never settling where the paper's robots
fail), how many of those kept Figs. 4/5's claims, and of those the one with
the most cells in band, with the cells it loses. A cell no evaluation
reaches, or reaches only by losing Figs. 4/5 or many other cells, is one the
searched model cannot give together with the rest of the paper.
"""
import json, math, re, sys

PAPER = [32, 19, 10, 10, None, None, 18, 16, 11.2, 11.2, 8.8, 5.0,
         math.inf, 22, None, 8.3, None, 4.5, 32, 18, 8.5, 10.8, 15.7, 12.5]
NAMES = [f'{a} {r} {q} {s}' for a in ('high', 'low') for r in ('flanking', 'centre')
         for q in ('settle', 'peak', 'overshoot') for s in ('off', 'on')]


def in_band(v, p):
    if p is None:
        return None
    if math.isinf(p):
        return v is None
    return v is not None and abs(v / p - 1) <= 0.25 + 1e-9


def read(paths):
    """Every evaluation of the logs: (its 24 cell values, whether Figs. 4/5
    held, its parameters, its number in its log)."""
    evals = []
    for f in paths:
        for line in open(f):
            if '::' not in line or line.startswith('BEST'):
                continue
            head, tail = line.rsplit('::', 1)
            vals = [None if t == '-' else float(t) for t in tail.split()]
            if len(vals) != len(PAPER):
                continue
            m = re.search(r'(\{.*\})', head)
            evals.append((vals, 'figs NO' not in head, json.loads(m.group(1)) if m else {}, int(head.split()[0])))
    return evals


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    evals = read(sys.argv[1:])
    print(f'{len(evals)} evaluations')

    def count(vals):
        return sum(1 for v, p in zip(vals, PAPER) if in_band(v, p))

    print('| cell | paper | in band in | with Figs. 4/5 | best such: cells in band | cells it loses |')
    print('|---|---|---|---|---|---|')
    for k, p in enumerate(PAPER):
        if p is None:
            continue
        hits = [e for e in evals if in_band(e[0][k], p)]
        kept = [e for e in hits if e[1]]
        best = max(kept, key=lambda e: count(e[0])) if kept else None
        lost = '' if best is None else ', '.join(
            NAMES[j] for j, (v, q) in enumerate(zip(best[0], PAPER)) if in_band(v, q) is False)
        paper = 'fails' if math.isinf(p) else p
        print(f"| {NAMES[k]} | {paper} | {len(hits)} | {len(kept)} | {'-' if best is None else count(best[0])} | {lost or '-'} |")


if __name__ == '__main__':
    main()
