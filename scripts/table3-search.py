#!/usr/bin/env python3
"""The paper-faithful tuning's search (issue 18), as run to choose the gains of
scenarios/fig9_*.toml and fig10_*.toml.

  scripts/table3-search.py [--seed S] [--evals N] [--bin TERRASIM] [--out DIR]
                           [--fix-wet] [--start JSON] [--sweep N [--jitter M]]

Random-walk hill climbing: each step moves 1-3 of the parameters below by a
log-normal factor (sigma 0.25, clamped to their ranges), runs the four Table III
scenarios from three starts (as bundled, and the flanking robots moved by
+-0.3 m: the lightly damped loop turns such a move into another run, so a
tuning is scored on all three) plus Figs. 4/5's low-adhesion runs with their
own gains on the same wet surface, and keeps the step if it lowers

    mean over the three starts of  sum over Table III's 20 decoded cells of
    min(|ln(ours / paper)|, 1)   ("fails": 0 if a flanking robot never settles)

plus 5 if Figs. 4/5 lose their claims (Fig. 4: 5-15 m overshoot on low
adhesion; Fig. 5: slip control at most 0.6x of it, settled within 20 s), the
bounds `tests/paper_claims.rs` asserts. Every evaluation is one line of
DIR/log_S: its score, cells within 25 % per start, Figs. 4/5, the
parameters and the 24 cell values of the bundled start (the order of
`scripts/table3-frontier.py`). The wet surface's peak scale and fall (c3/c1)
are searched as well, since the paper's Table III and Fig. 4 share one wet
surface whose data the paper does not give; `--fix-wet` keeps robot_wet as
it is (only the scenario files change). The walk starts from the committed
files' values; `--start` moves that to a point of an earlier log (its JSON
of parameters). `--sweep N` scores each
point as `terrasim table3` judges a sweep instead: N runs of each scenario
(`terrasim sweep`, starts moved within `--jitter` m, default 1), each cell's
mean over them (a settling time counts only if most runs settle; the
paper's "fails" only if most never do); the logged values are those means.
That is the honest objective for a loop whose single runs are chaotic, at
~N/4 times the cost of three starts. The paper's claims that
tests/paper_claims.rs asserts are not in the score: on the sweep means
they fail even where the test holds (the bundled tuning's centre's
low-adhesion overshoot is 24.7 -> 25.8 m with slip control over the sweep,
30.6 -> 18.4 m over the test's eight starts), so check candidates with
`scripts/table3-claims.py DIR/log_S N ...`.
"""
import argparse, concurrent.futures as cf, functools, json, math, os, random, re, shutil, subprocess, tomllib

from table3_cells import PAPER, in_band

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.join(HERE, '..')
# Table III as decoded (../shared/paper/NOTES.md), its cells' order and
# table3's in-band judgement: scripts/table3_cells.py.
RUNS = [('fig9_off', 'high'), ('fig9_on', 'high'), ('fig10_off', 'low'), ('fig10_on', 'low')]
# name: (least, largest); "formation.*" are scenario fields (--set). The walk
# starts from the bundled files' values (`bundled_start`), so its first
# evaluation is the committed tuning.
PARAMS = {'formation.dissipation_gain': (2000, 20000),
          'formation.max_side_torque': (0.8, 4.0),
          'formation.steering.kp': (0.3, 8.0),
          'formation.steering.kd': (0.02, 2.0),
          'formation.torque_per_force': (0.01, 0.1),
          'formation.set_point_fraction': (0.6, 1.0),
          'formation.leader_well.gain': (1500, 10000),
          'formation.slip_pid.kp': (0.2, 20.0),
          'formation.slip_pid.ki': (4.0, 400.0),
          'wet_scale': (0.4, 1.3),
          'wet_fall': (0.15, 0.75)}


@functools.cache
def bundled_start():
    """The parameters as committed: scenarios/fig9_on.toml's [formation] (the
    four files share them) and robot_wet's c1, c2, c3 (terrain/surfaces.toml)."""
    with open(os.path.join(ROOT, 'scenarios', 'fig9_on.toml'), 'rb') as f:
        form = tomllib.load(f)['formation']
    with open(os.path.join(ROOT, 'terrain', 'surfaces.toml'), 'rb') as f:
        wet = tomllib.load(f)['surface']['robot_wet']
    x = {}
    for k in PARAMS:
        if k.startswith('formation.'):
            v = form
            for part in k.split('.')[1:]:
                v = v[part]
            x[k] = float(v)
    x['wet_scale'] = 1.0
    x['wet_fall'] = wet['c3'] / wet['c1']
    return x, (wet['c1'], wet['c2'])


SHIFTS = [0.0, 0.3, -0.3]


def library(x, d):
    """A copy of terrain/surfaces.toml with robot_wet scaled; its path."""
    lib = open(os.path.join(ROOT, 'terrain', 'surfaces.toml')).read()
    _, wet = bundled_start()
    c1 = wet[0] * x['wet_scale']
    c3 = c1 * x['wet_fall']
    pat = r'(\[surface\.robot_wet\]\nmodel = "burckhardt"\n)c1 = [0-9.]+\nc2 = [0-9.]+\nc3 = [0-9.]+'
    new, n = re.subn(pat, r'\g<1>' + f'c1 = {c1:.6g}\nc2 = {wet[1]}\nc3 = {c3:.6g}', lib)
    if n != 1:
        raise SystemExit('terrain/surfaces.toml: robot_wet is not the Burckhardt c1/c2/c3 block this script edits')
    p = os.path.join(d, 'surfaces.toml')
    open(p, 'w').write(new)
    return p


def evaluate(x, args):
    lib = library(x, args.out)
    gains = [f'{k}={v}' for k, v in x.items() if k.startswith('formation.')]
    jobs = [((s, sh), ['terrain.size=[1000.0,1000.0]', f'surface_library={lib}',
                       f'robot[0].position=[0.0,{15 + sh}]', f'robot[2].position=[0.0,{-15 + sh / 2}]'] + gains)
            for s, _ in RUNS for sh in SHIFTS]
    jobs += [((s, 0.0), [f'surface_library={lib}']) for s in ('fig4_low', 'fig5_low')]

    def one(job):
        (stem, sh), sets = job
        out = os.path.join(args.out, f'out_{stem}_{sh}')
        cmd = [args.bin, 'run', os.path.join(ROOT, 'scenarios', f'{stem}.toml'), '--out', out, '--no-plots', '--no-mcap']
        for s in sets:
            cmd += ['--set', s]
        p = subprocess.run(cmd, capture_output=True, text=True, env=dict(os.environ, RUST_BACKTRACE='0'))
        return (stem, sh), (json.load(open(os.path.join(out, 'summary.json'))) if p.returncode == 0 else None)

    with cf.ThreadPoolExecutor(args.jobs) as ex:
        res = dict(ex.map(one, jobs))
    return None if any(v is None for v in res.values()) else res


def evaluate_sweep(x, args):
    """The four scenarios as sweeps of args.sweep runs, keyed (stem, run),
    and Figs. 4/5 as in `evaluate`; None if a run fails."""
    lib = library(x, args.out)
    sets = ['terrain.size=[1000.0,1000.0]', f'surface_library={lib}']
    sets += [f'{k}={v}' for k, v in x.items() if k.startswith('formation.')]
    res = {}
    env = dict(os.environ, RUST_BACKTRACE='0')
    for stem, _ in RUNS:
        out = os.path.join(args.out, f'sweep_{stem}')
        shutil.rmtree(out, ignore_errors=True)
        cmd = [args.bin, 'sweep', os.path.join(ROOT, 'scenarios', f'{stem}.toml'), '--runs', str(args.sweep),
               '--jitter', str(args.jitter), '--threads', str(args.jobs), '--out', out]
        for st in sets:
            cmd += ['--set', st]
        if subprocess.run(cmd, capture_output=True, text=True, env=env).returncode != 0:
            return None
        for k in range(args.sweep):
            res[(stem, k)] = json.load(open(os.path.join(out, f'run_{k}', 'summary.json')))
    for stem in ('fig4_low', 'fig5_low'):
        out = os.path.join(args.out, f'out_{stem}')
        cmd = [args.bin, 'run', os.path.join(ROOT, 'scenarios', f'{stem}.toml'), '--out', out, '--no-plots',
               '--no-mcap', '--set', f'surface_library={lib}']
        if subprocess.run(cmd, capture_output=True, text=True, env=env).returncode != 0:
            return None
        res[(stem, 0.0)] = json.load(open(os.path.join(out, 'summary.json')))
    return res


def sweep_means(res, n):
    """Each cell's value over a sweep of n runs, as `terrasim table3`
    judges it: the mean; a settling time only if most runs settle, and
    for the paper's "fails" None (never) if most runs never settle."""
    per_run = [cells(res, k) for k in range(n)]
    out = []
    for i in range(len(per_run[0])):
        vals = [r[i] for r in per_run if r[i] is not None]
        settling = i % 6 < 2
        if settling and 2 * len(vals) <= n:
            out.append(None)
        elif not vals:
            out.append(None)
        else:
            out.append(sum(vals) / len(vals))
    return out


def cells(res, sh):
    out = []
    for adh in ('high', 'low'):
        off, on = [s for s, a in RUNS if a == adh]
        for role in ('flanking', 'centre'):
            per = []
            for stem in (off, on):
                rs = [r for r in res[(stem, sh)]['formation']['robots'] if (r['name'] == 'centre') == (role == 'centre')]
                st = [r['settling_s'] for r in rs]
                per.append((None if None in st else sum(st) / len(st),
                            sum(r['peak_speed_mps'] for r in rs) / len(rs),
                            sum(r['overshoot_along_m' if role == 'centre' else 'overshoot_m'] for r in rs) / len(rs)))
            out += [per[0][0], per[1][0], per[0][1], per[1][1], per[0][2], per[1][2]]
    return out


def score(vals):
    s, n = 0.0, 0
    for o, q in zip(vals, PAPER):
        if q is None:
            continue
        if math.isinf(q):
            e = 0.0 if o is None else 1.0
        elif o is None:
            e = 1.0
        else:
            e = min(abs(math.log(max(o, 1e-3) / q)), 1.0)
        s += e
        # The count is table3's judgement (within 25 % either side), not
        # the score's log band, which would reject 0.75-0.8.
        n += in_band(o, q)
    return s, n


def figs_hold(res):
    a = res[('fig4_low', 0.0)]['formation']['robots'][0]
    b = res[('fig5_low', 0.0)]['formation']['robots'][0]
    ok = (5.0 <= a['overshoot_m'] <= 15.0 and b['overshoot_m'] <= 0.6 * a['overshoot_m']
          and a['settling_s'] is not None and b['settling_s'] is not None and b['settling_s'] < 20.0)
    return ok, (round(a['overshoot_m'], 2), round(b['overshoot_m'], 2), b['settling_s'])


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--evals', type=int, default=300)
    ap.add_argument('--jobs', type=int, default=2)
    ap.add_argument('--bin', default=os.path.join(ROOT, 'target', 'release', 'terrasim'))
    ap.add_argument('--out', default='out/table3-search')
    ap.add_argument('--fix-wet', action='store_true')
    ap.add_argument('--start', help='JSON of parameters to start from')
    ap.add_argument('--sweep', type=int, default=0, help='score on sweeps of this many runs')
    ap.add_argument('--jitter', type=float, default=1.0, help='the sweeps\' start disc radius, m')
    args = ap.parse_args()
    os.makedirs(args.out, exist_ok=True)
    random.seed(args.seed)
    start = dict(bundled_start()[0])
    x = dict(start)
    if args.start:
        x.update(json.loads(args.start))
    free = [k for k in PARAMS if not (args.fix_wet and k.startswith('wet_'))]
    if args.fix_wet:
        x.update({k: start[k] for k in PARAMS if k.startswith('wet_')})
    best = None
    log = open(os.path.join(args.out, f'log_{args.seed}'), 'a')
    for it in range(1, args.evals + 1):
        cand = dict(x)
        if best is not None:
            for k in random.sample(free, random.randint(1, 3)):
                lo, hi = PARAMS[k]
                cand[k] = round(min(hi, max(lo, cand[k] * math.exp(random.gauss(0, 0.25)))), 4)
        res = evaluate_sweep(cand, args) if args.sweep else evaluate(cand, args)
        if res is None:
            print(f'{it} fail {json.dumps(cand)}', file=log, flush=True)
            continue
        if args.sweep:
            vals = sweep_means(res, args.sweep)
            per = [score(vals)]
        else:
            per = [score(cells(res, sh)) for sh in SHIFTS]
            vals = cells(res, 0.0)
        s = sum(p[0] for p in per) / len(per)
        ok, fv = figs_hold(res)
        text = ' '.join('-' if v is None else str(round(v, 1)) for v in vals)
        print(f"{it} score {s:.3f} within {per[0][1]} ({[p[1] for p in per]}) figs {'ok' if ok else 'NO'} {fv} "
              f"{json.dumps(cand)} :: {text}", file=log, flush=True)
        pen = s + (0 if ok else 5)
        if best is None or pen < best:
            best, x = pen, cand
            print(f'BEST {pen:.3f} {per[0][1]} {json.dumps(cand)}', file=log, flush=True)


if __name__ == '__main__':
    main()
