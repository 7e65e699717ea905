"""Table III's cells as the table3 scripts share them (issue 18): the
decoded paper values in the order `scripts/table3-search.py` logs them, the
cells' names, `terrasim table3`'s in-band judgement, and the log reader."""
import json, math, re

# Per (adhesion high, low) x (role flanking, centre): settle off/on (s),
# peak off/on (m/s), overshoot off/on (m); None: empty; inf: "fails".
PAPER = [32, 19, 10, 10, None, None, 18, 16, 11.2, 11.2, 8.8, 5.0,
         math.inf, 22, None, 8.3, None, 4.5, 32, 18, 8.5, 10.8, 15.7, 12.5]
NAMES = [f'{a} {r} {q} {s}' for a in ('high', 'low') for r in ('flanking', 'centre')
         for q in ('settle', 'peak', 'overshoot') for s in ('off', 'on')]


def in_band(v, p):
    """As `terrasim table3` judges one value v (None: never settles) against
    the paper's p: within 25 %, or never settling where the paper "fails";
    None for an empty cell."""
    if p is None:
        return None
    if math.isinf(p):
        return v is None
    return v is not None and abs(v / p - 1) <= 0.25 + 1e-9


def count(vals):
    """How many of the 24 values are in band."""
    return sum(1 for v, p in zip(vals, PAPER) if in_band(v, p))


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
