#!/usr/bin/env python3
"""Per-piece error of a transfer onto the full ICT head (issue 6).

    facetransfer transfer --base ICT/base/neutral.obj --base-shapes ICT/base/shapes \
        --base-landmarks ICT/base/landmarks.json --target ICT/full/neutral.obj \
        --target-landmarks ICT/full/landmarks.json \
        --poses jawOpen,eyeBlink_L,eyeBlink_R,mouthSmile_L,mouthSmile_R,browInnerUp_L,eyeLookUp_L,eyeLookUp_R \
        --out-dir OUT
    python3 bench/eval_pieces.py ICT/full OUT

For each of full/'s 8 shapes and each piece (the geometry ranges of
ICT/README.md, teeth split by whether jawOpen moves them): E_rel where the
truth moves the piece by more than 0.2 mm on average, else the mean motion
the prediction gives a piece that should stay (in cm).
"""
import os
import sys

import numpy as np


def positions(path):
    with open(path) as f:
        return np.array([[float(x) for x in line.split()[1:4]] for line in f if line.startswith('v ')])


def main(full, pred):
    neutral = positions(os.path.join(full, 'neutral.obj'))
    jaw = np.linalg.norm(positions(os.path.join(full, 'shapes', 'jawOpen.obj')) - neutral, axis=1)
    teeth = np.zeros(len(neutral), bool)
    teeth[17039:21451] = True
    pieces = [('NarrowFace', np.arange(0, 6706)), ('Face+Head', np.arange(0, 11248)),
              ('MouthSocket', np.arange(11248, 13294)), ('EyeSockets', np.arange(13294, 14062)),
              ('GumsTongue', np.arange(14062, 17039)), ('UpperTeeth', np.where(teeth & (jaw <= 0.5))[0]),
              ('LowerTeeth', np.where(teeth & (jaw > 0.5))[0]), ('Eyeballs', np.arange(21451, 24591)),
              ('Lacrimal', np.arange(24591, 24999)), ('EyeBlend', np.arange(24999, 25047)),
              ('EyeOcclusion', np.arange(25047, 25351)), ('LashesLeft', np.arange(25351, 26035)),
              ('LashesRight', np.arange(26035, 26719))]
    for shape in sorted(os.listdir(os.path.join(full, 'shapes'))):
        truth = positions(os.path.join(full, 'shapes', shape)) - neutral
        got = positions(os.path.join(pred, shape)) - neutral
        cells = []
        for name, idx in pieces:
            err = np.linalg.norm(got[idx] - truth[idx], axis=1).mean()
            moved = np.linalg.norm(truth[idx], axis=1).mean()
            cells.append('%s %s' % (name, 'E%.2f' % (err / moved) if moved > 0.02 else '%.3fcm' % err))
        print('%-14s %s' % (shape[:-4], '  '.join(cells)))


if __name__ == '__main__':
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
