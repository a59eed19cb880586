# Our PC2 and MDD through Blender's Mesh Cache modifier on the target OBJ:
# with Frame Start = the first frame number, scene frame F shows the OBJ
# sequence's frame F. Usage: blender_point_cache.py -- TARGET.OBJ SEQ_DIR FIRST CACHE.pc2 CACHE.mdd
import glob
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_common as bc  # noqa: E402

target_obj, seq_dir, first, *caches = bc.args()
first = int(first)
frames = sorted(glob.glob(os.path.join(seq_dir, "*_[0-9]*.obj")))
t = bc.Checks()
t.check("OBJ frames to compare with", len(frames) >= 2, "%d in %s" % (len(frames), seq_dir))
for cache in caches:
    fmt = os.path.splitext(cache)[1][1:].upper()
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.obj(filepath=target_obj, split_mode="OFF", axis_forward="Y", axis_up="Z")
    o = bpy.context.selected_objects[0]
    m = o.modifiers.new("cache", "MESH_CACHE")
    m.cache_format = fmt
    m.filepath = cache
    m.frame_start = first  # FRAME mode ignores PC2's own start: sample = scene frame - Frame Start
    for k, path in enumerate(frames):
        bpy.context.scene.frame_set(first + k)
        ev = o.evaluated_get(bpy.context.evaluated_depsgraph_get())
        err = bc.max_error([tuple(v.co) for v in ev.data.vertices], bc.obj_vertices(path))
        t.check("%s frame %d = %s" % (fmt, first + k, os.path.basename(path)), err < 1e-5, "max error %g" % err)
t.finish()
