#!/usr/bin/env python3
"""Writes the small valid files that seed the fuzzers (next to this script).
Small on purpose: libFuzzer mutates the whole input, and each run takes
longer the bigger its largest seed. Run again after changing it; the output
is deterministic."""
import base64, json, os, struct

here = os.path.dirname(os.path.abspath(__file__))

def write(name, data):
    mode = 'wb' if isinstance(data, bytes) else 'w'
    with open(os.path.join(here, name), mode) as f:
        f.write(data)

# A unit cube: 8 vertices, 6 quads (12 triangles for STL).
V = [(x, y, z) for z in (0, 1) for y in (0, 1) for x in (0, 1)]
Q = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
T = [t for q in Q for t in ((q[0], q[1], q[2]), (q[0], q[2], q[3]))]

write('quad_uv_normals.obj',
      '# a quad and a triangle: UVs, normals, negative indices, an o line\n'
      'o face\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0.5\n'
      'vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\n'
      'g front\nusemtl skin\ns 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\nf -4//1 -1//1 -3//1\n')
write('cube.ply', 'ply\nformat ascii 1.0\ncomment unit cube\nelement vertex 8\n'
      'property float x\nproperty float y\nproperty float z\nelement face 6\n'
      'property list uchar int vertex_indices\nend_header\n' +
      ''.join('%g %g %g\n' % v for v in V) + ''.join('4 %d %d %d %d\n' % q for q in Q))
write('cube_binary.ply', ('ply\nformat binary_little_endian 1.0\nelement vertex 8\n'
      'property double x\nproperty double y\nproperty double z\nelement face 6\n'
      'property list uchar int vertex_indices\nend_header\n').encode() +
      b''.join(struct.pack('<3d', *v) for v in V) + b''.join(struct.pack('<B4i', 4, *q) for q in Q))
write('cube.off', 'OFF\n8 6 12\n' + ''.join('%g %g %g\n' % v for v in V) +
      ''.join('4 %d %d %d %d\n' % q for q in Q))

def normal(t):
    a, b, c = (V[i] for i in t)
    u = [b[k] - a[k] for k in range(3)]
    w = [c[k] - a[k] for k in range(3)]
    return (u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0])

write('cube_ascii.stl', 'solid cube\n' + ''.join(
    ' facet normal %g %g %g\n  outer loop\n' % normal(t) +
    ''.join('   vertex %g %g %g\n' % V[i] for i in t) + '  endloop\n endfacet\n' for t in T) + 'endsolid cube\n')
write('cube_binary.stl', b'binary cube'.ljust(80, b' ') + struct.pack('<I', len(T)) + b''.join(
    struct.pack('<3f', *normal(t)) + b''.join(struct.pack('<3f', *V[i]) for i in t) + b'\0\0' for t in T))

# glTF: the cube as triangles, one morph target (the top lifted), a sparse
# second target, UVs, normals, a node with a transform and a weights animation.
def gltf_model():
    pos = b''.join(struct.pack('<3f', *v) for v in V)
    nrm = b''.join(struct.pack('<3f', 0, 0, 1) for _ in V)
    uv = b''.join(struct.pack('<2f', v[0], v[1]) for v in V)
    idx = b''.join(struct.pack('<3H', *t) for t in T)
    lift = b''.join(struct.pack('<3f', 0, 0, 0.5 * v[2]) for v in V)
    sp_idx = struct.pack('<2B', 1, 5) + b'\0\0'
    sp_val = struct.pack('<6f', 0.1, 0, 0, 0.1, 0, 0)
    times = struct.pack('<3f', 0, 0.5, 1)
    weights = struct.pack('<6f', 0, 0, 1, 0.5, 0, 1)
    parts = [pos, nrm, uv, idx, lift, sp_idx, sp_val, times, weights]
    blob, views, off = b'', [], 0
    for p in parts:
        views.append({'buffer': 0, 'byteOffset': off, 'byteLength': len(p)})
        blob += p
        off += len(p)
    acc = [
        {'bufferView': 0, 'componentType': 5126, 'count': 8, 'type': 'VEC3', 'min': [0, 0, 0], 'max': [1, 1, 1]},
        {'bufferView': 1, 'componentType': 5126, 'count': 8, 'type': 'VEC3'},
        {'bufferView': 2, 'componentType': 5126, 'count': 8, 'type': 'VEC2'},
        {'bufferView': 3, 'componentType': 5123, 'count': 36, 'type': 'SCALAR'},
        {'bufferView': 4, 'componentType': 5126, 'count': 8, 'type': 'VEC3'},
        {'componentType': 5126, 'count': 8, 'type': 'VEC3',
         'sparse': {'count': 2, 'indices': {'bufferView': 5, 'componentType': 5121}, 'values': {'bufferView': 6}}},
        {'bufferView': 7, 'componentType': 5126, 'count': 3, 'type': 'SCALAR', 'min': [0], 'max': [1]},
        {'bufferView': 8, 'componentType': 5126, 'count': 6, 'type': 'SCALAR'},
    ]
    model = {
        'asset': {'version': '2.0', 'generator': 'make_seeds.py'},
        'scene': 0, 'scenes': [{'nodes': [0]}],
        'nodes': [{'children': [1], 'translation': [0, 1, 0]},
                  {'mesh': 0, 'rotation': [0, 0.7071068, 0, 0.7071068], 'scale': [1, 1, -1]}],
        'meshes': [{'name': 'cube', 'weights': [0, 0], 'extras': {'targetNames': ['lift', 'shear']},
                    'primitives': [{'attributes': {'POSITION': 0, 'NORMAL': 1, 'TEXCOORD_0': 2}, 'indices': 3,
                                    'mode': 4, 'targets': [{'POSITION': 4}, {'POSITION': 5}]}]}],
        'animations': [{'name': 'lift', 'samplers': [{'input': 6, 'output': 7, 'interpolation': 'LINEAR'}],
                        'channels': [{'sampler': 0, 'target': {'node': 1, 'path': 'weights'}}]}],
        'accessors': acc, 'bufferViews': views,
        'buffers': [{'byteLength': len(blob)}],
    }
    return model, blob

model, blob = gltf_model()
m = json.loads(json.dumps(model))
m['buffers'][0]['uri'] = 'data:application/octet-stream;base64,' + base64.b64encode(blob).decode()
write('cube_morph.gltf', json.dumps(m, indent=1) + '\n')

def glb(model, blob):
    js = json.dumps(model, separators=(',', ':')).encode()
    js += b' ' * (-len(js) % 4)
    blob += b'\0' * (-len(blob) % 4)
    body = struct.pack('<I4s', len(js), b'JSON') + js + struct.pack('<I4s', len(blob), b'BIN\0') + blob
    return struct.pack('<4sII', b'glTF', 2, 12 + len(body)) + body

write('cube_morph.glb', glb(model, blob))
