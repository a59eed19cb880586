#!/usr/bin/env python3
"""Where a transfer's correspondence is off, from an ICT case's truth (issue 7).

    python3 bench/truth_correspondence.py ICT/targets/dev_dense_id OUT [OUT2]

OUT holds the transfer's poses (`facetransfer transfer ... --out-dir OUT`),
at least the case's truth expressions. ICT's expression deltas do not depend
on the identity, so a target vertex's truth delta over the case's expressions
is the base's delta at its true base surface point, and a predicted delta is
(up to the motion's sizing) the base's delta at the point the transfer used.
For each target vertex in the face mask, both points are found by least
squares over the deltas on the base triangles within 2.5 cm of the vertex
(the truth fits to ~1e-5 cm, so the signature is unambiguous where the face
moves). Prints, per 1 cm band of height and four bands of x, the mean
offset (x, y, z, in base cm) of the used point from the true one and its mean
length; with OUT2, the same for it side by side.

Needs numpy and scipy (as ../shared/tools/eval_transfer.py).
"""
import os
import sys

import numpy as np
from scipy.spatial import cKDTree

# Base triangles this near a target vertex (cm) are searched; 2.5 reaches
# the true point of a face 1.4 cm from the base (bench/identity_cases.py).
REACH = 2.5


def read_obj(path, faces=False):
    verts, tris = [], []
    with open(path) as f:
        for line in f:
            if line.startswith('v '):
                verts.append([float(x) for x in line.split()[1:4]])
            elif faces and line.startswith('f '):
                idx = [int(t.split('/')[0]) - 1 for t in line.split()[1:]]
                tris.extend([idx[0], idx[k], idx[k + 1]] for k in range(1, len(idx) - 1))
    return (np.array(verts), np.array(tris)) if faces else np.array(verts)


def locate(signatures, positions, base, tris, base_sig, tree, residuals=None, reach=REACH):
    """The base surface point whose delta signature best matches each row,
    among the base triangles within `reach` of its position; with
    `residuals` (an array as long), how far each fit stays off."""
    out = np.zeros((len(signatures), 3))
    for k, (s, p) in enumerate(zip(signatures, positions)):
        cand = np.array(tree.query_ball_point(p, reach))
        if len(cand) == 0:
            cand = np.array([tree.query(p)[1]])
        t = tris[cand]
        a, b, c = base_sig[t[:, 0]], base_sig[t[:, 1]], base_sig[t[:, 2]]
        m = np.stack([b - a, c - a], axis=2)
        mtm = np.einsum('tki,tkj->tij', m, m) + 1e-12 * np.eye(2)
        uv = np.linalg.solve(mtm, np.einsum('tki,tk->ti', m, s - a)[..., None])[..., 0]
        uv = np.clip(uv, 0, 1)
        over = uv.sum(1) > 1
        uv[over] /= uv[over].sum(1)[:, None]
        fit = a + uv[:, :1] * (b - a) + uv[:, 1:] * (c - a)
        err = ((fit - s) ** 2).sum(1)
        i = np.argmin(err)
        w = np.array([1 - uv[i].sum(), uv[i, 0], uv[i, 1]])
        out[k] = w @ base[t[i]]
        if residuals is not None:
            residuals[k] = np.sqrt(err[i])
    return out


def main(case, preds):
    ict = os.path.dirname(os.path.dirname(os.path.abspath(case)))
    exprs = sorted(f[:-4] for f in os.listdir(os.path.join(case, 'truth')) if f.endswith('.obj'))
    base, tris = read_obj(os.path.join(ict, 'base', 'neutral.obj'), faces=True)
    base_sig = np.concatenate([read_obj(os.path.join(ict, 'base', 'shapes', e + '.obj')) - base for e in exprs], axis=1)
    target = read_obj(os.path.join(case, 'neutral.obj'))
    mask = np.loadtxt(os.path.join(case, 'face_mask.txt')).astype(bool)
    sel = np.where(mask)[0]
    tree = cKDTree(base[tris].mean(1))
    truth_sig = np.concatenate([read_obj(os.path.join(case, 'truth', e + '.obj')) - target for e in exprs], axis=1)
    true_pts = locate(truth_sig[sel], target[sel], base, tris, base_sig, tree)
    offsets = []
    for pred in preds:
        sig = np.concatenate([read_obj(os.path.join(pred, e + '.obj')) - target for e in exprs], axis=1)
        offsets.append(locate(sig[sel], target[sel], base, tris, base_sig, tree) - true_pts)
    p = target[sel]
    print('mean offset of the used base point from the true one (base cm): ' + ' | '.join(preds))
    for y in range(int(np.floor(p[:, 1].min())), int(np.ceil(p[:, 1].max()))):
        for x0, x1 in [(-9, -3), (-3, 0), (0, 3), (3, 9)]:
            m = (p[:, 1] >= y) & (p[:, 1] < y + 1) & (p[:, 0] >= x0) & (p[:, 0] < x1)
            if m.sum() < 5:
                continue
            cells = [f'{np.linalg.norm(d[m], axis=1).mean():.3f} {np.round(d[m].mean(0), 2)}' for d in offsets]
            print(f'y [{y:3d},{y + 1:3d}) x [{x0:2d},{x1:2d}) n {m.sum():4d}  ' + ' | '.join(cells))
    for pred, d in zip(preds, offsets):
        print(f'{pred}: mean offset length {np.linalg.norm(d, axis=1).mean():.3f} cm over {len(sel)} vertices')


if __name__ == '__main__':
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
