# Blender's glTF importer on our .glb: one Blender vertex per target vertex,
# in order, and one shape key per morph target under its name, holding the
# transferred pose. Usage: blender_gltf.py -- POSES.GLB TARGET.OBJ POSES_DIR ANIM.GLB
import os
import sys

import bpy
import numpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import blender_common as bc  # noqa: E402

numpy.bool = bool  # Blender 3.4's importer uses numpy.bool, gone in Debian's numpy 1.24

glb, target_obj, poses_dir, anim_glb = bc.args()
t = bc.Checks()


def import_mesh(path):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.ops.import_scene.gltf(filepath=path)
    meshes = [o for o in bpy.context.scene.objects if o.type == "MESH"]
    assert len(meshes) == 1, "%d mesh objects" % len(meshes)
    return meshes[0]


def y_up(co):
    """Blender's Z-up coordinates back to glTF's (and our OBJ's) Y-up ones."""
    return (co[0], co[2], -co[1])


o = import_mesh(glb)
neutral = bc.obj_vertices(target_obj)
t.check("vertex count", len(o.data.vertices) == len(neutral),
        "%d vertices, the target has %d" % (len(o.data.vertices), len(neutral)))
err = bc.max_error([y_up(v.co) for v in o.data.vertices], neutral)
t.check("vertex order", err < 1e-5, "max error %g" % err)

names = bc.glb_json(glb)["meshes"][0]["extras"]["targetNames"]
keys = o.data.shape_keys.key_blocks if o.data.shape_keys else []
t.check("shape key names", [k.name for k in keys] == ["Basis"] + names,
        "%s, wanted Basis + %s" % ([k.name for k in keys], names))
for name in names:
    pose = os.path.join(poses_dir, name + ".obj")
    if name in keys and os.path.exists(pose):
        err = bc.max_error([y_up(p.co) for p in keys[name].data], bc.obj_vertices(pose))
        t.check("shape key " + name + " is the transferred pose", err < 1e-5, "max error %g" % err)

o = import_mesh(anim_glb)
anim = o.data.shape_keys.animation_data if o.data.shape_keys else None
action = anim.action if anim else None
t.check("weights animation imported as a shape key action", action is not None and len(action.fcurves) > 0)
t.finish()
