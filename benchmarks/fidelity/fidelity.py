#!/usr/bin/env python3
"""Differential fidelity harness: qdgrasp against the seed's own code, pose by pose.

For every hand x object x method it draws N uniform genomes with the seed oracle
(../shared/seed-oracle/seed_eval.py: the seed's unmodified evaluation code on a pybullet built
from source), which maps them with the seed's prior and evaluates them (--fresh: each from a clean
simulation); the oracle also dumps its scene (S_c, the finder box). qdgrasp then maps the same
genomes with the seed's S_c (`qdgrasp evaluate --genomes ... --contact-points scene.json`) and
evaluates them. `--mode poses` instead feeds the oracle's poses to qdgrasp (`--poses`), which
isolates the physics from the mapping.

Writes, in --out:
  report.md          one table row per (hand, object, method): outcome-class agreement, the mix on
                     both sides, fitness agreement among poses both call grasped, the shakes'
                     verdicts, pose differences of the mapping, normals, joints after closing;
  disagreements.csv  every pose whose class or fitness differs, with the pose in the COM frame
                     and the commands that replay it on both sides;
  <hand>_<object>_<method>/  oracle.csv, oracle.genomes.csv, scene.json, qdgrasp.csv.

This is a benchmark (the oracle needs Debian's python3-open3d & co. and is slow), not a test.
Example (from the repository root, after `cmake --workflow --preset release`):
  python3 benchmarks/fidelity/fidelity.py --hands panda_2f allegro --objects banana bowl -n 2000
"""
import argparse
import csv
import math
import os
import subprocess
import sys
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
CLASSES = ['overlap', 'no_contact', 'grasped', 'mapping_failed']


def parse_args():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--hands', nargs='+', default=['panda_2f', 'robotiq_2f', 'bh280', 'allegro', 'shadow'])
    ap.add_argument('--objects', nargs='+', default=['banana', 'bowl'])
    ap.add_argument('--pairs', nargs='+', metavar='HAND:OBJECT', help='explicit pairs instead of hands x objects')
    ap.add_argument('--methods', nargs='+', default=['contact_me_scs'],
                    help='seed method names (their prior maps the genomes): contact_me_scs, approach_me_scs, '
                         'antipodal_me_scs (panda_2f only), me_scs (raw)')
    ap.add_argument('-n', type=int, default=2000, help='uniform genomes per hand, object and method')
    ap.add_argument('--seed', type=int, default=0, help="numpy seed of the oracle's genomes")
    ap.add_argument('--mode', choices=['genomes', 'poses'], default='genomes')
    ap.add_argument('--no-fresh', action='store_true', help="the oracle's default mode (motor targets leak between "
                                                           "evaluations, as in the seed) instead of --fresh")
    ap.add_argument('--workers', type=int, default=2, help='oracle worker processes')
    ap.add_argument('--threads', type=int, default=2, help='qdgrasp evaluation threads')
    ap.add_argument('--oracle', default=str(ROOT.parent / 'shared' / 'seed-oracle' / 'seed_eval.py'))
    ap.add_argument('--qdgrasp', default=str(ROOT / 'build' / 'release' / 'examples' / 'qdgrasp'))
    ap.add_argument('--assets', default=str(ROOT.parent / 'shared' / 'assets'))
    ap.add_argument('--out', default='fidelity')
    ap.add_argument('--resume', action='store_true', help='keep oracle outputs already in --out')
    return ap.parse_args()


def read(path):
    with open(path, newline='') as f:
        return {r['id']: r for r in csv.DictReader(f)}


def outcome(r):
    if r.get('invalid_reason') == 'mapping_failed':
        return 'mapping_failed'
    if r['is_valid'] == '0':
        return 'overlap'
    return 'grasped' if r['is_success'] == '1' else 'no_contact'


def num(r, k):
    v = r.get(k, '')
    return float(v) if v not in ('', None) else None


def rotation_angle(qa, qb):
    """Angle of the rotation between two unit quaternions (x, y, z, w), robust near 0."""
    x1, y1, z1, w1 = -qa[0], -qa[1], -qa[2], qa[3]
    x2, y2, z2, w2 = qb
    w = w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2
    x = w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2
    y = w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2
    z = w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2
    return 2.0 * math.atan2(math.sqrt(x * x + y * y + z * z), abs(w))


def compare(seed, ours):
    ids = [i for i in seed if i in ours]
    conf = Counter((outcome(seed[i]), outcome(ours[i])) for i in ids)
    both = [i for i in ids if outcome(seed[i]) == outcome(ours[i]) == 'grasped']
    fit_agree = sum(num(seed[i], 'fitness') == num(ours[i], 'fitness') for i in both)
    shakes = {}
    for axis in ('z', 'rx'):
        shakes[axis] = Counter((seed[i].get(f'shake_{axis}_ok', ''), ours[i].get(f'shake_{axis}_ok', '')) for i in both)
    dpos, dang, dnormal = [], [], 0
    for i in ids:
        if seed[i]['x'] == '' or ours[i]['x'] == '':
            continue
        pa = [float(seed[i][k]) for k in 'xyz']
        pb = [float(ours[i][k]) for k in 'xyz']
        dpos.append(math.dist(pa, pb))
        dang.append(rotation_angle([float(seed[i][k]) for k in ('qx', 'qy', 'qz', 'qw')],
                                   [float(ours[i][k]) for k in ('qx', 'qy', 'qz', 'qw')]))
        if seed[i].get('normal_x', '') and ours[i].get('normal_x', ''):
            na = [float(seed[i]['normal_' + c]) for c in 'xyz']
            nb = [float(ours[i]['normal_' + c]) for c in 'xyz']
            dnormal += math.dist(na, nb) > 1e-6
    joints = {}
    for k in (ours[ids[0]] if ids else {}):
        if not k.startswith('q_') or k not in seed[ids[0]]:
            continue
        d = sorted(abs(float(seed[i][k]) - float(ours[i][k])) for i in both if seed[i][k] and ours[i][k])
        if d:
            joints[k[2:]] = (d[len(d) // 2], d[-1])
    mix = lambda rows: Counter(outcome(rows[i]) for i in ids)
    return {'n': len(ids), 'conf': conf, 'agree': sum(v for (a, b), v in conf.items() if a == b),
            'both': len(both), 'fit_agree': fit_agree, 'shakes': shakes, 'dpos': sorted(dpos),
            'dang': sorted(dang), 'dnormal': dnormal, 'joints': joints, 'mix_seed': mix(seed), 'mix_ours': mix(ours)}


def run(cmd, log):
    t = time.time()
    with open(log, 'w') as f:
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    if rc != 0:
        sys.exit(f'fidelity: command failed ({rc}), see {log}: {" ".join(cmd)}')
    return time.time() - t


def main():
    a = parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, dis = [], []
    pairs = [tuple(p.split(':', 1)) for p in a.pairs] if a.pairs else [(h, o) for h in a.hands for o in a.objects]
    for hand, obj in pairs:
        for method in a.methods:
            if method.startswith('antipodal') and hand != 'panda_2f':
                continue  # the seed's antipodal prior is Panda-only
            d = out / f'{hand}_{obj}_{method}'
            d.mkdir(exist_ok=True)
            oracle_csv, genomes, scene, ours_csv = d / 'oracle.csv', d / 'oracle.genomes.csv', d / 'scene.json', d / 'qdgrasp.csv'
            t_oracle = 0.0
            if not (a.resume and oracle_csv.exists() and scene.exists()):
                cmd = ['python3', a.oracle, '--robot', hand, '--object', obj, '--random', str(a.n), '--seed', str(a.seed),
                       '--method', method, '--workers', str(a.workers), '--dump-scene', str(scene), '--out', str(oracle_csv),
                       '--genomes-out', str(genomes)]
                if not a.no_fresh:
                    cmd.append('--fresh')
                t_oracle = run(cmd, d / 'oracle.log')
            qd = [a.qdgrasp, 'evaluate', '--hand', hand, '--object', obj, '--assets', a.assets, '--frame', 'com',
                  '--out', str(ours_csv), '--threads', str(a.threads)]
            if a.mode == 'genomes':
                qd += ['--genomes', str(genomes), '--method', method, '--contact-points', str(scene)]
            else:
                poses = d / 'oracle.poses.csv'
                with open(oracle_csv, newline='') as f, open(poses, 'w', newline='') as g:
                    r = csv.DictReader(f)
                    w = csv.DictWriter(g, fieldnames=r.fieldnames)
                    w.writeheader()
                    for row in r:
                        if row['x'] != '':
                            w.writerow(row)
                qd += ['--poses', str(poses)]
            t_ours = run(qd, d / 'qdgrasp.log')
            seed, ours = read(oracle_csv), read(ours_csv)
            c = compare(seed, ours)
            c.update(hand=hand, obj=obj, method=method, t_oracle=t_oracle, t_ours=t_ours)
            rows.append(c)
            for i in seed:
                if i not in ours:
                    continue
                s, q = seed[i], ours[i]
                if outcome(s) != outcome(q) or (outcome(s) == 'grasped' and num(s, 'fitness') != num(q, 'fitness')):
                    pose = ' '.join(s[k] for k in ('x', 'y', 'z', 'qx', 'qy', 'qz', 'qw')) if s['x'] else ''
                    extra = ''
                    if s.get('synergy', ''):
                        extra = f' --synergy {s["synergy"]}'
                    if s.get('bh_j11_init', ''):
                        extra = f' --init-joints {s["bh_j11_init"]} {s["bh_j21_init"]}'
                    dis.append({'hand': hand, 'object': obj, 'method': method, 'id': i,
                                'seed_class': outcome(s), 'qdgrasp_class': outcome(q),
                                'seed_fitness': s['fitness'], 'qdgrasp_fitness': q['fitness'],
                                'seed_overlap_distance': s.get('overlap_min_dist', ''),
                                'pose_com': pose,
                                'replay_qdgrasp': f'qdgrasp evaluate --hand {hand} --object {obj} --frame com --pose {pose}{extra}'
                                if pose else ''})
            print(f'{hand} / {obj} / {method}: class {100 * c["agree"] / max(1, c["n"]):.1f}%, fitness '
                  f'{c["fit_agree"]} / {c["both"]}', flush=True)
    write_report(out, rows, a)
    with open(out / 'disagreements.csv', 'w', newline='') as f:
        fields = ['hand', 'object', 'method', 'id', 'seed_class', 'qdgrasp_class', 'seed_fitness', 'qdgrasp_fitness',
                  'seed_overlap_distance', 'pose_com', 'replay_qdgrasp']
        w = csv.DictWriter(f, fieldnames=fields)
        w.writeheader()
        w.writerows(dis)
    print(f'wrote {out / "report.md"} and {out / "disagreements.csv"} ({len(dis)} disagreements)')


def pct(x, n):
    return f'{100 * x / n:.1f}' if n else '-'


def write_report(out, rows, a):
    lines = [f'# Fidelity: qdgrasp against the seed oracle ({a.mode} mode, {"default" if a.no_fresh else "--fresh"} oracle, '
             f'{a.n} uniform genomes, numpy seed {a.seed})', '',
             'Classes per pose: overlap / no contact / grasped (mapping failures apart). Mix: seed -> qdgrasp, %. '
             'Fitness: agreement among poses both call grasped. Shakes: seed-kept / qdgrasp-kept counts among those. '
             'Pose: the mapping of the same genome, max |dp| (m) and max angle (rad); normals differing by > 1e-6.', '',
             '| hand | object | method | n | class agreement | overlap | no contact | grasped | fitness agreement | '
             'z shake kept (seed / ours) | rx shake kept (seed / ours) | max pose dp / angle | normals differ | '
             'joints after closing, median / max abs diff | oracle s | qdgrasp s |',
             '|' + '---|' * 16]
    for c in rows:
        n = c['n']
        ms, mo = c['mix_seed'], c['mix_ours']
        mix = [f'{pct(ms[k], n)} -> {pct(mo[k], n)}' for k in ('overlap', 'no_contact', 'grasped')]
        kept = {ax: (sum(v for (s, _), v in c['shakes'][ax].items() if s == '1'),
                     sum(v for (_, o), v in c['shakes'][ax].items() if o == '1')) for ax in ('z', 'rx')}
        dp = f'{c["dpos"][-1]:.2g} / {c["dang"][-1]:.2g}' if c['dpos'] else '-'
        joints = ', '.join(f'{k} {m:.3f}/{x:.3f}' for k, (m, x) in list(c['joints'].items())[:4])
        lines.append(f'| {c["hand"]} | {c["obj"]} | {c["method"]} | {n} | {pct(c["agree"], n)}% | {mix[0]} | {mix[1]} | '
                     f'{mix[2]} | {c["fit_agree"]} / {c["both"]} ({pct(c["fit_agree"], c["both"])}%) | '
                     f'{kept["z"][0]} / {kept["z"][1]} | {kept["rx"][0]} / {kept["rx"][1]} | {dp} | {c["dnormal"]} | '
                     f'{joints} | {c["t_oracle"]:.0f} | {c["t_ours"]:.1f} |')
    lines += ['', '## Confusion matrices (seed class -> qdgrasp class: count)', '']
    for c in rows:
        pairs = ', '.join(f'{s} -> {o}: {v}' for (s, o), v in sorted(c['conf'].items()))
        lines.append(f'- {c["hand"]} / {c["obj"]} / {c["method"]}: {pairs}')
    (out / 'report.md').write_text('\n'.join(lines) + '\n')


if __name__ == '__main__':
    main()
