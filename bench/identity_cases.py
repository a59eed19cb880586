#!/usr/bin/env python3
"""New ICT identities made from the developer cases (issue 7).

    python3 bench/identity_cases.py ICT OUT SPEC [SPEC ...]

ICT is ../shared/data/ict; OUT gets data/ict/base (a link to ICT's) and one
case folder per SPEC under data/ict/targets, so that
`facetransfer_accuracy --shared OUT --cases NAME ...` runs its variants on
them. A SPEC is CASE:c[+OTHER:c2 ...]: CASE's mesh, with the identity
base + c (CASE's identity offset) + c2 (OTHER's) ...; NAME is the SPEC with
':' as '_' and '+' as '_and_' (dev_remesh_id:-1 -> dev_remesh_id_-1).

An ICT target is `base + sum_i a_i (identity_i - base)`, so a case's own
identity offset, scaled by c, is another identity of the same family: c = -1
flips every coefficient's sign (still |a_i| in [1, 2], as the hidden targets
are drawn), c = 1.5 takes them to [1.5, 3]; the sum of two cases' offsets
mixes their modes. The expressions' deltas do not depend on the identity,
so each truth shape moves with its neutral.

The offset at a target vertex is its position less its true base point, which
the truth gives: the vertex's deltas over the case's expressions are the base's
deltas at that point, found by least squares on the base triangles within
1.5 cm (bench/truth_correspondence.py's search). Where nothing moves in those
expressions (the back of the head, and the nose and temples of the cases with
8 shapes) the point is unknown; there the offset is filled in smoothly from
around, so the new face is still a smooth change of the case's own.

Needs numpy and scipy.
"""
import json
import os
import shutil
import sys

import numpy as np
from scipy.sparse import coo_matrix, csr_matrix, diags
from scipy.sparse.linalg import spsolve
from scipy.spatial import cKDTree

from truth_correspondence import locate


def read_obj(path):
    verts, faces = [], []
    with open(path) as f:
        for line in f:
            if line.startswith('v '):
                verts.append([float(x) for x in line.split()[1:4]])
            elif line.startswith('f '):
                faces.append([int(t.split('/')[0]) - 1 for t in line.split()[1:]])
    return np.array(verts), faces


def triangles(faces):
    return np.array([[f[0], f[k], f[k + 1]] for f in faces for k in range(1, len(f) - 1)])


def frame(meta):
    """Maps between a case's frame and ICT's: (position to ICT, offset to
    ICT, offset from ICT). meta.json's transform is
    x_target = s (c + R (S (x_ict - c))) + t."""
    tr = meta.get('transform')
    if not tr:
        return (lambda x: x), (lambda d: d), (lambda d: d)
    c = np.array(tr['centre'])
    stretch = np.array(tr.get('stretch_xyz', [1, 1, 1]))
    r = np.array(tr['similarity']['rotation_matrix'])
    s = tr['similarity']['uniform_scale']
    t = np.array(tr['similarity']['translation'])
    return ((lambda x: c + (((x - t) / s - c) @ r) / stretch),
            (lambda d: ((d / s) @ r) / stretch),
            (lambda d: s * ((stretch * d) @ r.T)))


def graph_laplacian(n, tris):
    e = np.concatenate([tris[:, [0, 1]], tris[:, [1, 2]], tris[:, [2, 0]]])
    e = np.concatenate([e, e[:, ::-1]])
    w = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(n, n)).tocsr()
    w.data[:] = 1.0
    return diags(np.asarray(w.sum(1)).ravel()) - w


def fill(values, known, lap):
    """Harmonic extension of values[known] over the mesh graph."""
    unknown = ~known
    if not unknown.any():
        return values
    a = csr_matrix(lap[unknown][:, unknown])
    rhs = -lap[unknown][:, known] @ values[known]
    out = values.copy()
    out[unknown] = np.column_stack([spsolve(a, rhs[:, d]) for d in range(3)])
    return out


def smooth(values, lap, steps):
    deg = lap.diagonal()
    adj = diags(deg) - lap
    for _ in range(steps):
        values = 0.5 * values + 0.5 * (adj @ values) / deg[:, None]
    return values


def write_obj(path, verts, faces=None):
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        for v in verts:
            f.write(f'v {v[0]:.6f} {v[1]:.6f} {v[2]:.6f}\n')
        for face in faces or []:
            f.write('f ' + ' '.join(str(i + 1) for i in face) + '\n')
    os.replace(tmp, path)


class Base:
    """The ICT base, read once for every case: its neutral, triangles, the
    centres' tree the search needs, and its shapes as they are asked for."""

    def __init__(self, ict):
        self.dir = os.path.join(ict, 'base')
        self.neutral, faces = read_obj(os.path.join(self.dir, 'neutral.obj'))
        self.tris = triangles(faces)
        self.tree = cKDTree(self.neutral[self.tris].mean(1))
        self.deltas = {}

    def signature(self, exprs):
        for e in exprs:
            if e not in self.deltas:
                self.deltas[e] = read_obj(os.path.join(self.dir, 'shapes', e + '.obj'))[0] - self.neutral
        return np.concatenate([self.deltas[e] for e in exprs], axis=1)


class Identity:
    """One developer case: its mesh and truth, and each vertex's identity
    offset and base point (in the ICT frame)."""

    def __init__(self, ict, case, base):
        self.name = case
        self.src = os.path.join(ict, 'targets', case)
        self.meta = json.load(open(os.path.join(self.src, 'meta.json')))
        back, dback, self.dfwd = frame(self.meta)
        self.exprs = sorted(f[:-4] for f in os.listdir(os.path.join(self.src, 'truth')) if f.endswith('.obj'))
        self.target, self.faces = read_obj(os.path.join(self.src, 'neutral.obj'))
        target = back(self.target)
        self.truth = {e: read_obj(os.path.join(self.src, 'truth', e + '.obj'))[0] for e in self.exprs}
        sig = np.concatenate([dback(self.truth[e] - self.target) for e in self.exprs], axis=1)
        resid = np.zeros(len(sig))
        # The cases lie within 1.2 cm of the base; a wider search finds
        # more false points where little moves.
        pts = locate(sig, target, base.neutral, base.tris, base.signature(self.exprs), base.tree, resid, reach=1.5)
        size = np.linalg.norm(sig, axis=1)
        known = (size > 0.02) & (resid < 0.05 * size)
        lap = graph_laplacian(len(target), triangles(self.faces))
        self.offset = smooth(fill(target - pts, known, lap), lap, 10)
        self.points = np.where(known[:, None], pts, target - self.offset)
        self.tree = cKDTree(self.points)
        self.mask = np.loadtxt(os.path.join(self.src, 'face_mask.txt')).astype(bool)
        print(f'{case}: true points found for {known.sum()} of {len(target)} vertices '
              f'({known[self.mask].sum()} of {self.mask.sum()} in the face mask); identity offset over the mask: '
              f'mean {np.linalg.norm(self.offset[self.mask], axis=1).mean():.3f} cm, '
              f'max {np.linalg.norm(self.offset[self.mask], axis=1).max():.3f} cm')

    def offset_at(self, points):
        """This identity's offset at base points, from its 8 nearest."""
        d, i = self.tree.query(points, k=8)
        w = 1.0 / (d + 1e-3) ** 2
        return np.einsum('pk,pkd->pd', w, self.offset[i]) / w.sum(1)[:, None]


def make(out, spec, identities):
    terms = [(t.split(':')[0], float(t.split(':')[1])) for t in spec.split('+')]
    mesh = identities[terms[0][0]]
    total = sum(c * (mesh.offset if name == mesh.name else identities[name].offset_at(mesh.points))
                for name, c in terms)
    name = spec.replace(':', '_').replace('+', '_and_')
    dst = os.path.join(out, 'data', 'ict', 'targets', name)
    os.makedirs(os.path.join(dst, 'truth'), exist_ok=True)
    move = mesh.dfwd(total - mesh.offset)
    write_obj(os.path.join(dst, 'neutral.obj'), mesh.target + move, mesh.faces)
    for e in mesh.exprs:
        write_obj(os.path.join(dst, 'truth', e + '.obj'), mesh.truth[e] + move)
    for f in ('landmarks.json', 'face_mask.txt'):
        shutil.copyfile(os.path.join(mesh.src, f), os.path.join(dst, f))
    meta = dict(mesh.meta, identity_cases=f'{spec}: made by bench/identity_cases.py')
    with open(os.path.join(dst, 'meta.json'), 'w') as f:
        json.dump(meta, f, indent=1)
    print(f'  {name}: offset from the base over the mask mean '
          f'{np.linalg.norm(total[mesh.mask], axis=1).mean():.3f} cm, '
          f'max {np.linalg.norm(total[mesh.mask], axis=1).max():.3f} cm')


def main():
    if len(sys.argv) < 4:
        sys.exit(__doc__)
    ict, out = os.path.abspath(sys.argv[1]), sys.argv[2]
    specs = sys.argv[3:]
    os.makedirs(os.path.join(out, 'data', 'ict', 'targets'), exist_ok=True)
    link = os.path.join(out, 'data', 'ict', 'base')
    if not os.path.exists(link):
        os.symlink(os.path.join(ict, 'base'), link)
    names = sorted({t.split(':')[0] for s in specs for t in s.split('+')})
    base = Base(ict)
    identities = {n: Identity(ict, n, base) for n in names}
    for spec in specs:
        make(out, spec, identities)


if __name__ == '__main__':
    main()
