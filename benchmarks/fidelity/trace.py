#!/usr/bin/env python3
"""The seed's pybullet, one pose, the state after every Bullet step: the seed-side twin of
`qdgrasp evaluate --pose ... --trace FILE` (same columns), to find the step where the two
simulations part (docs/fidelity.md).

    python3 benchmarks/fidelity/trace.py --robot bh280 --object tennis_ball --poses pose.csv --out seed_trace.csv
    qdgrasp evaluate --hand bh280 --object tennis_ball --frame com --pose X Y Z QX QY QZ QW \
        --init-joints J11 J21 --trace ours_trace.csv
    python3 benchmarks/fidelity/trace.py --compare seed_trace.csv ours_trace.csv

`--poses` takes the oracle's pose table (its first row is traced). Observers only read the
simulation: the seed's code runs unchanged (the oracle's own rule, ../shared/seed-oracle/README.md).
"""
import argparse
import csv
import math
import os
import sys
from pathlib import Path

ORACLE = Path(__file__).resolve().parents[3] / 'shared' / 'seed-oracle'


def record(argv):
    os.environ['SEED_ORACLE_NO_REEXEC'] = '1'
    sys.path.insert(0, str(Path(os.environ.get('QDGRASP_SEED_ORACLE', ORACLE))))
    import seed_eval as se
    rows = []
    orig_build = se.build_seed

    def build_seed(args, obj_name, obj_root):
        env = orig_build(args, obj_name, obj_root)
        bc, rec = se.G['bc'], se.G['rec']
        ids, names = se.G['joint_ids'], se.G['joint_names']
        orig_step = bc.stepSimulation
        counter = {'k': 0}

        def step(*a, **k):
            res = orig_step(*a, **k)
            counter['k'] += 1
            if rec.overlap is None:
                phase = 'settle'
            elif rec.cur_joint is not None:
                phase = {2: 'translation', 3: 'rotation'}[rec.cur_joint] + ' %d' % len(rec.blocks[rec.cur_joint])
            else:
                phase = 'closing'
            q = [bc.getJointState(env.robot_id, j)[0] for j in ids]
            pos, orn = bc.getBasePositionAndOrientation(env.obj_id)
            n_h = len(bc.getContactPoints(bodyA=env.robot_id, bodyB=env.obj_id))
            n_f = sum(len(bc.getContactPoints(bodyA=env.robot_id, bodyB=env.obj_id, linkIndexA=f))
                      for f in env.list_id_gripper_fingers)
            row = {'step': counter['k'], 'phase': phase}
            for c, v in zip(['mount_x', 'mount_y', 'mount_z', 'mount_rx', 'mount_ry', 'mount_rz'], q[:6]):
                row[c] = v
            for nm, v in zip(names[6:], q[6:]):
                row['q_' + nm] = v
            for c, v in zip(['obj_x', 'obj_y', 'obj_z', 'obj_qx', 'obj_qy', 'obj_qz', 'obj_qw'], list(pos) + list(orn)):
                row[c] = v
            row['hand_points'], row['finger_points'] = n_h, n_f
            # manifolds in the dispatcher's order: getContactPoints lists points manifold by
            # manifold; consecutive points on one link are one manifold here (a link has one
            # manifold per object hull, so two in a row may merge)
            groups, points = [], []
            for c in bc.getContactPoints(bodyA=env.robot_id, bodyB=env.obj_id):
                # pybullet: contactNormalOnB points from B (the object) to A (the hand)
                points.append(' '.join(['base' if c[3] < 0 else se.G['link_names'][c[3]]] +
                                       ['%.9g' % v for v in [c[8], *c[7], *c[5], c[9]]]))
                name = 'base' if c[3] < 0 else se.G['link_names'][c[3]]
                if groups and groups[-1][0] == name:
                    groups[-1][1] += 1
                else:
                    groups.append([name, 1])
            row['manifolds'] = ';'.join('%s:%d' % (n, k) for n, k in groups)
            row['points'] = ';'.join(points)
            rows.append(row)
            return res
        bc.stepSimulation = step
        orig_eval = se.eval_item

        def eval_item(item):
            rows.clear()
            counter['k'] = 0
            return orig_eval(item)
        se.eval_item = eval_item
        return env
    se.build_seed = build_seed
    p = argparse.ArgumentParser()
    p.add_argument('--out', required=True)
    args, rest = p.parse_known_args(argv)
    args.out = str(Path(args.out).resolve())  # the oracle works in a scratch folder
    tmp = args.out + '.oracle.csv'
    # one pose, evaluated first after the scene is built: the clean state (no --fresh fork, so the
    # observers' rows stay in this process)
    items_path = str(Path(rest[rest.index('--poses') + 1]).resolve())
    with open(items_path) as f:
        lines = f.read().splitlines()
    one = args.out + '.pose.csv'
    with open(one, 'w') as f:
        f.write('\n'.join(lines[:2]) + '\n')
    rest[rest.index('--poses') + 1] = one
    se.main(rest + ['--out', tmp, '--quiet'])
    cols = list(rows[0].keys()) if rows else []
    with open(args.out, 'w', newline='') as f:
        w = csv.DictWriter(f, fieldnames=cols)
        w.writeheader()
        w.writerows(rows)
    print('trace.py: %d steps -> %s' % (len(rows), args.out))


def compare(seed_path, ours_path, tol):
    seed = list(csv.DictReader(open(seed_path)))
    ours = list(csv.DictReader(open(ours_path)))
    cols = [c for c in seed[0] if c not in ('step', 'phase', 'manifolds', 'points') and c in ours[0]]
    first = None
    print('steps: seed %d, qdgrasp %d' % (len(seed), len(ours)))
    for a, b in zip(seed, ours):
        d = {c: abs(float(a[c]) - float(b[c])) for c in cols}
        worst = max(d, key=d.get)
        if a['phase'] != b['phase'] or d[worst] > tol:
            if first is None:
                first = a['step']
            print('step %s %s/%s: largest difference %s %.3g (seed %s, qdgrasp %s); points seed %s/%s, qdgrasp %s/%s'
                  % (a['step'], a['phase'], b['phase'], worst, d[worst], a[worst], b[worst], a['hand_points'],
                     a['finger_points'], b['hand_points'], b['finger_points']))
            if a.get('manifolds') != b.get('manifolds'):
                print('    manifolds seed [%s], qdgrasp [%s]' % (a.get('manifolds'), b.get('manifolds')))
    print('first step beyond %.g: %s' % (tol, first))


if __name__ == '__main__':
    if len(sys.argv) > 1 and sys.argv[1] == '--compare':
        compare(sys.argv[2], sys.argv[3], float(sys.argv[4]) if len(sys.argv) > 4 else 1e-3)
    else:
        record(sys.argv[1:])
