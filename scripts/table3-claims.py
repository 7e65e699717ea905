#!/usr/bin/env python3
"""The paper's claims (tests/paper_claims.rs, the `paper_tuning` tests) for
points of a `scripts/table3-search.py` log (issue 18).

  scripts/table3-claims.py LOG [N ...] [--missed-by N]

For each evaluation number N: its parameters copied into fig9_off/on and
fig10_off/on, the release build of `cargo test --test paper_claims
paper_tuning` run on them (~1 min a point on two cores), and a line with its cells in band and the claims it breaks (high:
slip control shortens the high-adhesion settling; centre: it modestly cuts
the centre's low-adhesion overshoot; flank: the flanking robots lose control
on low adhesion only without it). The four files are restored afterwards,
whatever happens. `--missed-by N` checks every evaluation that reaches a
cell evaluation N misses, and prints per missed cell how many reach it and
which claims they break: what gaining that cell would cost.
"""
import argparse, json, os, re, subprocess

from table3_cells import NAMES, PAPER, count, in_band, read

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, '..')
STEMS = ['fig9_off', 'fig9_on', 'fig10_off', 'fig10_on']
CLAIMS = {'paper_tuning_slip_control_shortens_high_adhesion_settling': 'high',
          'paper_tuning_slip_control_modestly_cuts_the_centre_overshoot_on_low_adhesion': 'centre',
          'paper_tuning_flanking_robots_keep_directional_control_only_with_slip_control': 'flank'}


def apply(text, x):
    """Scenario text with the searched [formation] values of x."""
    g = lambda k: x[f'formation.{k}']
    subs = [(r'^leader_well = \{ gain = [0-9.]+,', f'leader_well = {{ gain = {g("leader_well.gain")},'),
            (r'^dissipation_gain = [0-9.]+', f'dissipation_gain = {g("dissipation_gain")}'),
            (r'^torque_per_force = [0-9.]+', f'torque_per_force = {g("torque_per_force")}'),
            (r'^max_side_torque = [0-9.]+', f'max_side_torque = {g("max_side_torque")}'),
            (r'^steering = \{ kp = [0-9.]+, ki = 0.0, kd = [0-9.]+ \}',
             f'steering = {{ kp = {g("steering.kp")}, ki = 0.0, kd = {g("steering.kd")} }}'),
            (r'^slip_pid = \{ kp = [0-9.]+, ki = [0-9.]+,', f'slip_pid = {{ kp = {g("slip_pid.kp")}, ki = {g("slip_pid.ki")},'),
            (r'^set_point_fraction = [0-9.]+', f'set_point_fraction = {g("set_point_fraction")}')]
    for pat, rep in subs:
        text, n = re.subn(pat, rep, text, flags=re.M)
        if n != 1:
            raise SystemExit(f'a fig9/fig10 scenario has no single line matching {pat}')
    return text


def test_binary():
    """The release build of tests/paper_claims.rs, built before any scenario
    file is touched: the files are read at run time, but the library embeds
    them, so `cargo test` on edited files would rebuild it twice per point."""
    out = subprocess.run(['cargo', 'test', '--release', '--locked', '--test', 'paper_claims', '--no-run',
                          '--message-format=json'], cwd=ROOT, capture_output=True, text=True, check=True).stdout
    for line in out.splitlines():
        msg = json.loads(line)
        if msg.get('reason') == 'compiler-artifact' and msg['target']['name'] == 'paper_claims' and msg.get('executable'):
            return msg['executable']
    raise SystemExit('cargo built no paper_claims test binary')


def broken(binary, x):
    """The claims the point x breaks, run on the repository's scenario files."""
    paths = [os.path.join(ROOT, 'scenarios', f'{s}.toml') for s in STEMS]
    kept = [open(p).read() for p in paths]
    try:
        for p, t in zip(paths, kept):
            open(p, 'w').write(apply(t, x))
        out = subprocess.run([binary, 'paper_tuning'], cwd=ROOT, capture_output=True, text=True,
                             env=dict(os.environ, RUST_BACKTRACE='0')).stdout
    finally:
        for p, t in zip(paths, kept):
            open(p, 'w').write(t)
    res = re.search(r'^test result: \w+\. (\d+) passed; (\d+) failed', out, re.M)
    if res is None or int(res.group(1)) + int(res.group(2)) != len(CLAIMS):
        raise SystemExit('the paper_claims binary did not run the three paper_tuning tests:\n' + out[-2000:])
    listed = out.rsplit('\nfailures:\n', 1)[1] if int(res.group(2)) else ''
    names = [CLAIMS[n] for n in CLAIMS if re.search(rf'^    {n}$', listed, re.M)]
    if len(names) != int(res.group(2)):
        raise SystemExit('could not tell which paper_tuning tests failed:\n' + out[-2000:])
    return names


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    ap.add_argument('log')
    ap.add_argument('evals', nargs='*', type=int)
    ap.add_argument('--missed-by', type=int)
    args = ap.parse_args()
    evals = {e[3]: e for e in read([args.log])}
    todo = list(args.evals)
    missed = []
    if args.missed_by is not None:
        ref = evals[args.missed_by][0]
        missed = [k for k, p in enumerate(PAPER) if in_band(ref[k], p) is False]
        todo += [n for n, e in evals.items() if any(in_band(e[0][k], PAPER[k]) for k in missed)]
    binary = test_binary()
    result = {}
    for n in dict.fromkeys(todo):
        result[n] = broken(binary, evals[n][2])
        print(f'evaluation {n}: {count(evals[n][0])} cells in band, breaks: {", ".join(result[n]) or "none"}', flush=True)
    if missed:
        print(f'\n| cell evaluation {args.missed_by} misses | paper | evaluations reaching it | of them breaking: high / centre / flank / none |')
        print('|---|---|---|---|')
        for k in missed:
            hits = [n for n, e in evals.items() if in_band(e[0][k], PAPER[k])]
            tally = ' / '.join(str(sum(c in result[n] for n in hits)) for c in ('high', 'centre', 'flank'))
            print(f'| {NAMES[k]} | {PAPER[k]} | {len(hits)} | {tally} / {sum(not result[n] for n in hits)} |')


if __name__ == '__main__':
    main()
