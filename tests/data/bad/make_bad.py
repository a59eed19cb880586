#!/usr/bin/env python3
"""Writes the broken files of tests/data/bad/ (next to this script). Each one
is listed in expected.tsv with the reader that must refuse it and a piece of
the message; tests/lib/bad_files_test.cpp checks both. The output is
deterministic: run it again after editing and commit what changed."""
import base64, json, os, random, struct

here = os.path.dirname(os.path.abspath(__file__))

def write(name, data):
    with open(os.path.join(here, name), 'wb') as f:
        f.write(data.encode() if isinstance(data, str) else data)

rng = random.Random(6)
garbage = bytes(rng.randrange(256) for _ in range(700))
deep = '[' * 5000 + ']' * 5000  # far past the nesting limit, still small

# --- OBJ
write('empty.obj', b'')
write('garbage.obj', garbage)
write('truncated.obj', 'v 0 0 0\nv 1 0 0\nv 0 1')
write('face_index_out_of_range.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n')
write('face_index_zero.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n')
write('face_relative_before_first.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf -1 -2 -4\n')
write('face_index_huge.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999\n')
write('face_two_corners.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n')
write('uv_index_out_of_range.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nf 1/1 2/5 3/1\n')
write('normal_index_out_of_range.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf 1//1 2//1 3//2\n')
write('nan_coordinate.obj', 'v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n')
write('inf_coordinate.obj', 'v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n')
write('overflow_coordinate.obj', 'v 0 0 0\nv 1 0 1e999\nv 0 1 0\nf 1 2 3\n')
write('no_faces.obj', 'v 0 0 0\nv 1 0 0\nv 0 1 0\n')
write('non_utf8_content.obj', b'o caf\xe9\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl \xff\xfe\nf 1 2 3 9\n')

# --- PLY, OFF, STL (OpenMesh)
ply_head = 'ply\nformat ascii 1.0\nelement vertex %s\nproperty float x\nproperty float y\nproperty float z\n' \
           'element face %s\nproperty list uchar int vertex_indices\nend_header\n'
tri = '0 0 0\n1 0 0\n0 1 0\n'
write('empty.ply', b'')
write('huge_vertex_count.ply', ply_head % ('999999999999', '1') + tri + '3 0 1 2\n')
write('huge_vertex_count_binary.ply', (ply_head.replace('ascii', 'binary_little_endian') % ('4000000000', '1')).encode()
      + struct.pack('<9f', 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack('<B3i', 3, 0, 1, 2))
write('huge_face_count.ply', ply_head % ('3', '2000000000') + tri + '3 0 1 2\n')
write('truncated.ply', ply_head % ('8', '1') + tri)
write('face_index_out_of_range.ply', ply_head % ('3', '1') + tri + '3 0 1 7\n')
write('nan_coordinate.ply', ply_head % ('3', '1') + '0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n')
# Three triangles on one edge: OpenMesh could read it only by adding vertices.
write('non_manifold_edge.ply', ply_head % ('5', '3') + tri + '0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n')
# Found by fuzz_openmesh: OpenMesh 9 crashed (SEGV) on a property line
# before any element line, here a mangled "element vertex 8".
write('property_before_element.ply', ply_head.replace('element vertex %s', 'eleme nvtertex %s') % ('8', '1') + tri)
write('property_first.ply', 'ply\nformat ascii 1.0\nproperty float x\n' + ply_head[len('ply\nformat ascii 1.0\n'):] % ('3', '1') + tri + '3 0 1 2\n')
# Found by fuzz_openmesh: OpenMesh 9 looped forever on a property without a name.
write('property_without_name.ply', ply_head.replace('property float y\n', 'property float \n') % ('3', '1')
      + tri + '3 0 1 2\n')
# Found by fuzz_openmesh: OpenMesh 9 looped forever on a mangled version and
# a property name with bytes outside ASCII.
write('bad_version_binary_name.ply', b'ply\nformat ascii \x8d.0\nelement vertex 3\nproperty float v\xf2\x8f\n'
      b'end_header\n' + tri.encode())
# Found by fuzz_openmesh: OpenMesh 9 looped forever on a negative index.
write('negative_index.ply', ply_head % ('3', '1') + tri + '3 1 0  -1 0\n')
write('word_for_number.ply', ply_head % ('3', '1') + '0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n')
write('no_header_end.ply', 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n')
write('garbage.ply', b'ply\n' + garbage)
# Found by fuzz_openmesh: two format lines (ASCII, then binary) and a second
# vertex element; OpenMesh took the ASCII one and reserved 2 GB.
write('ply_two_formats.ply', 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n'
      'format binary_little_endian 1.0\nelement vertex 4\nproperty double x\nend_header\n0\n1\n2\n')
# Found by fuzz_openmesh: comment and obj_info lines of binary bytes crash
# OpenMesh's format probe (SEGV in _PLYReader_::can_u_read). The input as found:
write('ply_binary_comment.ply', base64.b64decode(
    'cGx5CmZvcm1hdCBhc2NpaSAxLjAKY29tbWVudCD///////9//////wED/////////2VudCB2'
    'ZXJ0ZXQKY29tbWVudCBhc2NpaSAxLjAKY29tbWVudCD///////9//////wED/////////2Vu'
    'dCB2ZXJ0ZXQKY29tbWVudCA0IHQgdmVydGV4IDkxLiA2q2Fz22NpaSAgOQpvYmpfaW5mbyBt'
    'ZW50/zAKY29tbWVudCD///////8AAAAAAAAAT////////2VudCB2ZXJ0ZXQKY29tbWVudCA0'
    'IHQgdmVydGV4IDkKb2JqX2luZm8gbWVudCA2q2Fz22NpaSAgOQpvYmpfaW5mbyBtZW50//8g'
    'NP8Kb2JqX2luZm8gbWVudCA2YGFzY2lpICA5Cm9ial9pbmZvIDQgdCB2ZXJ0ZXggOTEuIDar'
    'YXPbY2lpICA5Cm9ial9pbmZvIG1lbnT/MApjb21tZW50IP///////wAAAAAAAABP////////'
    'ZW50IHZlcnRldApjb21tZW50IDQgdCB2ZXJ0ZXggOQpvYmpfaW5mbyBtZW50IDarYXPbY2lp'
    'ICA5Cm9ial9pbmZvIG1lbnT//yA0/wpvYmpfaW5mbyBwcm9wZXJ0eSBsaXN0IHVjaGFyIGlu'
    'dCB2ZXJuZGljZXMKZW5kX2hlYWRlcgoxIDAgMAoxMCAgMAowIDEgMAowIC0xIDAKIDAgMDEK'
    'MyAwIDEgMgozIDEgMCAzCiAwMSAzbWVudCA2YGFzY2lpICA5Cm9ial9pbmZvIG1lbnT//yAz'
    '//f//3ViZWZvcm1hdG50NQo='))
# Found by fuzz_openmesh: a face element with no properties (its list line
# turned into an obj_info) announced 2e9 faces; OpenMesh reserved 8 GB.
write('ply_element_without_properties.ply', 'ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\n'
      'property float y\nproperty float z\nelement face 2000000000\nobj_info list uchar int vertex_indices\n'
      'end_header\n' + tri)
write('ply_element_twice.ply', 'ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n'
      'element vertex 1\nproperty float y\nend_header\n0\n1\n')
write('empty.off', b'')
# Found by fuzz_openmesh: a form feed alone on a face line passed as not
# blank, then held no corner count (a null dereference in the check itself).
write('off_form_feed_face.off', b'OFF\n\n0 1 01\n\x0c')
write('huge_count.off', 'OFF\n999999999999 1 0\n' + tri + '3 0 1 2\n')
write('truncated.off', 'OFF\n8 1 0\n' + tri)
write('face_index_out_of_range.off', 'OFF\n3 1 0\n' + tri + '3 0 1 9\n')
write('comment.off', 'OFF\n# a comment\n3 1 0\n' + tri + '3 0 1 2\n')
write('counts_on_magic_line.off', 'OFF 3 1 0\n' + tri + '3 0 1 2\n')
# Found by fuzz_openmesh: OpenMesh read the counts from the second line and
# reserved for 90 billion vertices.
write('magic_with_garbage.off', b'OFF' + b'\xff' * 8 + b'0  00 0\n 000000000090000000000end_header0T0000p0ob\n')
write('negative_index.off', 'OFF\n3 1 0\n' + tri + '3 0 -1 2\n')
write('word_for_number.off', 'OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n')
# Found by fuzz_openmesh: OpenMesh took a number after a 1-corner face for
# the next face's corner count and reserved 2 GB.
write('one_corner_face.off', 'OFF\n3 2 0\n' + tri + '1 1 0\n0 0 155555555555555555555\n')
write('blank_line.off', 'OFF\n3 1 0\n0 0 0\n\n1 0 0\n0 1 0\n3 0 1 2\n')
write('empty.stl', b'')
write('garbage.stl', garbage)
write('binary_count_too_big.stl', b'x'.ljust(80, b' ') + struct.pack('<I', 0xFFFFFFF0) + struct.pack('<12f', *([0] * 12)) + b'\0\0')

# --- glTF / GLB
def blob_of(parts):
    blob, views = b'', []
    for p in parts:
        views.append({'buffer': 0, 'byteOffset': len(blob), 'byteLength': len(p)})
        blob += p + b'\0' * (-len(p) % 4)
    return blob, views

pos = struct.pack('<9f', 0, 0, 0, 1, 0, 0, 0, 1, 0)

def triangle(count=3, idx_values=(0, 1, 2), byte_length=None, targets=True, pos_bytes=pos):
    blob, views = blob_of([pos_bytes, struct.pack('<3H', *idx_values), pos])
    acc = [{'bufferView': 0, 'componentType': 5126, 'count': count, 'type': 'VEC3'},
           {'bufferView': 1, 'componentType': 5123, 'count': 3, 'type': 'SCALAR'},
           {'bufferView': 2, 'componentType': 5126, 'count': 3, 'type': 'VEC3'}]
    prim = {'attributes': {'POSITION': 0}, 'indices': 1}
    if targets:
        prim['targets'] = [{'POSITION': 2}]
    model = {'asset': {'version': '2.0'}, 'scene': 0, 'scenes': [{'nodes': [0]}], 'nodes': [{'mesh': 0}],
             'meshes': [{'primitives': [prim]}], 'accessors': acc, 'bufferViews': views,
             'buffers': [{'byteLength': len(blob) if byte_length is None else byte_length}]}
    return model, blob

def gltf(model, blob):
    m = json.loads(json.dumps(model))
    m['buffers'][0]['uri'] = 'data:application/octet-stream;base64,' + base64.b64encode(blob).decode()
    return json.dumps(m) + '\n'

def glb(model, blob, bin_length=None, total=None):
    js = json.dumps(model, separators=(',', ':')).encode()
    js += b' ' * (-len(js) % 4)
    blob += b'\0' * (-len(blob) % 4)
    body = struct.pack('<I4s', len(js), b'JSON') + js + \
        struct.pack('<I4s', len(blob) if bin_length is None else bin_length, b'BIN\0') + blob
    return struct.pack('<4sII', b'glTF', 2, 12 + len(body) if total is None else total) + body

write('empty.glb', b'')
write('empty.gltf', b'')
write('garbage.gltf', garbage)
write('not_glb_magic.glb', garbage)
write('glb_short_header.glb', b'glTF\x02\0\0\0')
m, b = triangle()
# The BIN chunk and the buffer claim 8 bytes more than the file has: tinygltf
# 2.7 alone forgets the chunk header in its bound and would copy past the end.
m['buffers'][0]['byteLength'] = len(b) + 8
write('glb_bin_chunk_longer_than_file.glb', glb(m, b, bin_length=len(b) + 8))
m, b = triangle()
write('glb_bin_chunk_4gb.glb', glb(m, b, bin_length=0xFFFFFFF0))
write('glb_length_longer_than_file.glb', glb(m, b, total=100000))
# Found by fuzz_gltf: a total length below the headers' 20 bytes wrapped the
# chunk bounds around and the BIN chunk header was read past the data.
write('glb_length_below_header.glb', glb(m, b, total=11))
write('gltf_accessor_count_beyond_buffer.gltf', gltf(*triangle(count=1000000000)))
write('gltf_buffer_bytelength_wrong.gltf', gltf(*triangle(byte_length=1000000000)))
write('gltf_index_out_of_range.gltf', gltf(*triangle(idx_values=(0, 1, 99))))
write('gltf_nan_position.gltf', gltf(*triangle(pos_bytes=struct.pack('<9f', 0, 0, 0, float('nan'), 0, 0, 0, 1, 0))))
write('gltf_no_morph_targets.gltf', gltf(*triangle(targets=False)))
m, b = triangle()
m['buffers'][0]['uri'] = 'missing-buffer.bin'
write('gltf_missing_external_buffer.gltf', json.dumps(m))
m, b = triangle()
text = gltf(m, b).rstrip()
write('gltf_deep_nesting.gltf', text[:-1] + ', "extras": ' + deep + '}')
write('gltf_non_utf8_name.gltf', gltf(*triangle()).replace('"asset"', '"name": "caf\udce9", "asset"')
      .encode('utf-8', 'surrogateescape'))

# --- landmarks (read against data/demo/target_coarse/neutral.obj)
with open(os.path.join(here, '../../../data/demo/target_coarse/landmarks.json')) as f:
    good = json.load(f)

def lm(edit, name):
    d = json.loads(json.dumps(good))
    edit(d)
    write(name, json.dumps(d, indent=1) + '\n')

lm(lambda d: d['landmarks'][3].__setitem__('name', 'left_ear'), 'landmarks_wrong_name.json')
lm(lambda d: d['landmarks'].pop(), 'landmarks_missing.json')
lm(lambda d: d['landmarks'][0].__setitem__('vertex', 99999999), 'landmarks_out_of_range.json')
lm(lambda d: d['landmarks'][0].__setitem__('vertex', 4294967301), 'landmarks_int_overflow.json')
lm(lambda d: d['landmarks'][2].__setitem__('vertex', -3), 'landmarks_negative.json')
lm(lambda d: d['landmarks'][5].__setitem__('id', 2), 'landmarks_duplicate.json')
lm(lambda d: d['landmarks'][5].__setitem__('id', 4294967297), 'landmarks_id_overflow.json')
lm(lambda d: d.__setitem__('format', 1), 'landmarks_format_number.json')
lm(lambda d: d['scale_points'].__setitem__('chin', d['scale_points']['forehead']), 'landmarks_same_scale_points.json')
lm(lambda d: d['landmarks'][1].__setitem__('vertex', 'seven'), 'landmarks_vertex_string.json')
write('landmarks_empty.json', b'')
write('landmarks_garbage.json', garbage)
write('landmarks_non_utf8.json', json.dumps(good).replace('"mesh"', '"m\udcffsh"').encode('utf-8', 'surrogateescape'))
write('landmarks_deep_nesting.json', '{"format": "facetransfer-landmarks/1", "x": ' + deep + '}')

# --- timeline
def tl(obj, name):
    write(name, json.dumps(obj) + '\n')

tl({'format': 2, 'clips': []}, 'timeline_format_number.json')
tl({'format': 'facetransfer-timeline/1', 'clips': [{'pose': 'jawOpen', 'start': 0, 'end': 1e300}]},
   'timeline_huge_end.json')
tl({'format': 'facetransfer-timeline/1', 'fps': 1000, 'clips': [{'pose': 'jawOpen', 'start': 0, 'end': 80000}]},
   'timeline_too_many_frames.json')
tl({'format': 'facetransfer-timeline/1', 'clips': [{'pose': 'jawOpen', 'start': -5, 'end': 1}]},
   'timeline_negative_start.json')
tl({'format': 'facetransfer-timeline/1', 'clips': [{'pose': 'jawOpen', 'start': 'soon', 'end': 1}]},
   'timeline_wrong_type.json')
tl({'format': 'facetransfer-timeline/1', 'clips': [{'pose': 'jawOpen', 'start': 2, 'end': 1}]},
   'timeline_end_before_start.json')
tl({'format': 'facetransfer-timeline/1', 'clips': [{'pose': 'jawOpen', 'weight': 1e30}]},
   'timeline_huge_weight.json')
tl({'format': 'facetransfer-timeline/1', 'clips': [{'pose': 'take', 'start': 0, 'end': 2, 'keys':
    {'poses': ['jawOpen', 'eyeBlink_L'], 'times': [0, 1], 'weights': [[0, 1], [1]]}}]},
   'timeline_keys_ragged.json')
tl({'format': 'facetransfer-timeline/1', 'clips': [{'pose': 'take', 'start': 0, 'end': 2, 'keys':
    {'poses': ['jawOpen'], 'times': [0, 1, 0.5], 'weights': [[0], [1], [0]]}}]},
   'timeline_keys_time_goes_back.json')
write('timeline_empty.json', b'')
write('timeline_deep_nesting.json', '{"format": "facetransfer-timeline/1", "x": ' + deep + '}')

# --- project files (the app's facetransfer-project/1)
with open(os.path.join(here, '../../../data/demo.ftproj')) as f:
    proj = json.load(f)

def pj(edit, name):
    d = json.loads(json.dumps(proj))
    edit(d)
    write(name, json.dumps(d, indent=1) + '\n')

pj(lambda d: d['settings'].__setitem__('smooth_depth', 1e30), 'project_smooth_depth_huge.ftproj')
pj(lambda d: d['settings'].__setitem__('radius', -1), 'project_negative_radius.ftproj')
pj(lambda d: d['settings'].__setitem__('method', 'magic'), 'project_unknown_method.ftproj')
pj(lambda d: d.__setitem__('base', 'demo/base/neutral.obj'), 'project_base_not_object.ftproj')
pj(lambda d: d['target'].__setitem__('mesh', 42), 'project_mesh_not_string.ftproj')
pj(lambda d: d['timeline'].__setitem__('format', None), 'project_timeline_format.ftproj')
pj(lambda d: d.__setitem__('format', 'facetransfer-project/2'), 'project_wrong_format.ftproj')
pj(lambda d: d['base'].__setitem__('animations', [{'take': 'take.csv'}]), 'project_animation_unknown.ftproj')
write('project_garbage.ftproj', garbage)

# --- Live Link Face CSV (readLiveLinkCsv)
ll_head = 'Timecode,BlendShapeCount,EyeBlinkLeft,JawOpen\n'
write('livelink_no_timecode.csv', 'Time,BlendShapeCount,EyeBlinkLeft\n0,1,0.5\n')
write('livelink_short_row.csv', ll_head + '10:20:30:00.000,2,0.1,0.2\n10:20:30:01.000,2,0.1\n')
write('livelink_not_a_number.csv', ll_head + '10:20:30:00.000,2,0.1,wide\n')
write('livelink_frame_past_fps.csv', ll_head + '10:20:30:75.000,2,0.1,0.2\n')
write('livelink_time_goes_back.csv', ll_head + '10:20:30:02.000,2,0.1,0.2\n10:20:30:01.000,2,0.1,0.2\n')
write('livelink_garbage.csv', garbage)
