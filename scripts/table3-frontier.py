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
import math, sys

from table3_cells import NAMES, PAPER, count, in_band, read


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    evals = read(sys.argv[1:])
    print(f'{len(evals)} evaluations')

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
