// Format dispatch. PLY, OFF and STL go through OpenMesh's readers; OBJ has its
// own reader (obj_io.cpp) and glTF goes through tinygltf (gltf_io.cpp).
#include "facetransfer/error.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>

#include <cmath>
#include <filesystem>

namespace ft {
namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using OMPoly = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

Mesh readWithOpenMesh(const std::string& path) {
  OMPoly om;
  OpenMesh::IO::Options opt;
  if (!OpenMesh::IO::read_mesh(om, path, opt))
    throw InputError(path, "cannot read the file as " + extensionOf(path) + " (malformed or unsupported)");
  Mesh m;
  m.name = path;
  m.positions.reserve(om.n_vertices());
  for (auto vh : om.vertices()) {
    const auto& p = om.point(vh);
    const Vec3 v(p[0], p[1], p[2]);
    if (!std::isfinite(v.x()) || !std::isfinite(v.y()) || !std::isfinite(v.z()))
      throw InputError(path, "vertex " + std::to_string(vh.idx()) + " has a NaN or infinite coordinate");
    m.positions.push_back(v);
  }
  std::vector<int> poly;
  for (auto fh : om.faces()) {
    poly.clear();
    for (auto vh : om.fv_range(fh)) poly.push_back(vh.idx());
    m.addPolygon(poly);
  }
  return m;
}

}  // namespace

Mesh readMesh(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(path, "file not found");
  const std::string ext = extensionOf(path);
  Mesh m;
  if (ext == "obj")
    m = readObj(path);
  else if (ext == "gltf" || ext == "glb")
    m = readGltfMesh(path);
  else if (ext == "ply" || ext == "off" || ext == "stl")
    m = readWithOpenMesh(path);
  else
    throw InputError(path, "unknown mesh format '." + ext + "' (use OBJ, PLY, OFF, STL, glTF or GLB)");
  if (m.positions.empty()) throw InputError(path, "the mesh has no vertices");
  if (m.polygonCount() == 0) throw InputError(path, "the mesh has no faces");
  return m;
}

}  // namespace ft
