# Blender's OBJ importers on our OBJ sequence frames: the vertex count and the
# order of the `v` lines are kept, which the Mesh Cache modifier and shape
# keys rely on. The legacy importer must be told split_mode='OFF' ("Keep Vert
# Order"); the C++ importer of 3.2+ keeps the order by itself.
# Usage: blender_obj_seq.py -- FRAME.OBJ...
import os
import sys

import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_common as bc  # noqa: E402

t = bc.Checks()
importers = {
    "import_scene.obj split_mode=OFF":
        lambda p: bpy.ops.import_scene.obj(filepath=p, split_mode="OFF", axis_forward="Y", axis_up="Z"),
    "wm.obj_import": lambda p: bpy.ops.wm.obj_import(filepath=p, forward_axis="Y", up_axis="Z"),
}
for frame in bc.args():
    want = bc.obj_vertices(frame)
    for label, run in importers.items():
        bpy.ops.wm.read_factory_settings(use_empty=True)
        run(frame)
        meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
        name = os.path.basename(frame) + " via " + label
        if len(meshes) != 1:
            t.check(name, False, "%d mesh objects" % len(meshes))
            continue
        got = [tuple(v.co) for v in meshes[0].data.vertices]
        t.check(name + ": vertex count", len(got) == len(want), "%d, wanted %d" % (len(got), len(want)))
        if len(got) == len(want):
            err = bc.max_error(got, want)
            t.check(name + ": vertex order", err < 1e-6, "max error %g" % err)
t.finish()
