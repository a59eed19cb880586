// glTF 2.0 import and export through tinygltf (Debian's compiled build, so no
// TINYGLTF_IMPLEMENTATION here).
//
// Reading trusts nothing in the file: tinygltf parses the JSON and loads the
// buffers, and everything after that (accessor and buffer view ranges, strides,
// sparse indices, vertex indices, node hierarchy, finite numbers) is checked
// here before it is used, with the element named in the InputError. Counts are
// checked against the bytes that back them before anything is allocated, and
// all decoding of one file shares a size budget, so a small hostile file cannot
// make us allocate gigabytes by pointing many accessors at the same data.
//
// Conventions:
//  - Mesh::uvs use the OBJ convention (v up from the bottom of the image),
//    glTF's TEXCOORD_0 has v down from the top: v is flipped both ways.
//  - A node transform with a negative determinant mirrors the mesh; baking it
//    into the positions reverses the triangle corner order so that the faces
//    keep their outward side (glTF renders such nodes with flipped winding).
//  - Writing puts the node transform the mesh was read with back on the node
//    and writes local coordinates (the inverse of the baking), reversing the
//    corners again under a mirror, so an export lines up with its source.
//  - Primitives that share the same vertex accessors (as some exporters write
//    a multi-material mesh) share their vertices instead of copying them.
#include "facetransfer/gltf_io.h"

#include "facetransfer/error.h"
#include "facetransfer/io.h"
#include "facetransfer/json_guard.h"

#include <nlohmann/json.hpp>
#include <tiny_gltf.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "gltf_io.cpp reads glTF's little-endian buffers directly"
#endif

namespace ft {
namespace {

using Mat4 = Eigen::Matrix4d;
using Mat3 = Eigen::Matrix3d;

std::string str(size_t v) { return std::to_string(v); }

// ---------------------------------------------------------------------------
// Loading the file

bool skipImage(tinygltf::Image*, const int, std::string*, std::string*, int, int,
               const unsigned char*, int, void*) {
  return true;  // images are never needed: do not decode them
}

std::string oneLine(std::string s) {
  for (auto& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// Our own file callbacks for tinygltf: only regular files are read (a FIFO
// named by a buffer URI would block, a device would never end), paths are
// taken literally, and input given in memory may not reach the disk at all.
struct FileAccess {
  bool allowed = false;
};

bool fsExists(const std::string& path, void* user) {
  std::error_code ec;
  return static_cast<FileAccess*>(user)->allowed && std::filesystem::is_regular_file(path, ec);
}

std::string fsExpand(const std::string& path, void*) { return path; }

bool fsRead(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  if (!static_cast<FileAccess*>(user)->allowed) {
    *err = "external files cannot be used by a glTF given in memory";
    return false;
  }
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    *err = "not a regular file";
    return false;
  }
  const auto size = std::filesystem::file_size(path, ec);
  if (ec || size >= std::numeric_limits<uint32_t>::max()) {
    *err = ec ? ec.message() : "larger than 4 GiB";
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  out->resize(static_cast<size_t>(size));
  if (!in || !in.read(reinterpret_cast<char*>(out->data()), static_cast<std::streamsize>(size))) {
    *err = "cannot read the file";
    return false;
  }
  return true;
}

bool fsWrite(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  *err = "FaceTransfer writes glTF through its own atomic writer";
  return false;
}

uint32_t le32(const unsigned char* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

// tinygltf 2.7 lets a BIN chunk's length run 8 bytes past the end of the data
// (it forgets the chunk's own header) and then copies from there, so the
// chunk layout is checked here first.
void checkGlbLayout(const unsigned char* b, size_t size, const std::string& path) {
  if (size < 20) throw InputError(path, "GLB: " + str(size) + " bytes is shorter than a GLB header (20 bytes)");
  const uint32_t version = le32(b + 4), length = le32(b + 8), jsonLength = le32(b + 12), jsonType = le32(b + 16);
  if (version != 2) throw InputError(path, "GLB: version " + std::to_string(version) + " (only 2 is supported)");
  if (length > size)
    throw InputError(path, "GLB: the header gives a length of " + std::to_string(length) +
                               " bytes, but the file has only " + str(size));
  // Below 20 the bounds below would wrap around (fuzz_gltf found this).
  if (length < 20)
    throw InputError(path, "GLB: the header gives a length of " + std::to_string(length) +
                               " bytes, less than the 20 bytes of the headers themselves");
  if (jsonType != 0x4E4F534Au) throw InputError(path, "GLB: the first chunk is not JSON");
  if (jsonLength == 0 || jsonLength > length - 20)
    throw InputError(path, "GLB: JSON chunk length " + std::to_string(jsonLength) + " runs past the end of the data (" +
                               std::to_string(length) + " bytes)");
  const size_t binAt = 20 + size_t(jsonLength);
  if (binAt == length) return;
  if (length - binAt < 8)
    throw InputError(path, "GLB: " + str(length - binAt) + " bytes after the JSON chunk are too few for a chunk header");
  const uint32_t binLength = le32(b + binAt);
  if (binLength > length - binAt - 8)
    throw InputError(path, "GLB: BIN chunk length " + std::to_string(binLength) + " runs past the end of the data (" +
                               str(length - binAt - 8) + " bytes left)");
}

/// Parses glTF or GLB bytes. `baseDir` resolves external buffers; empty means
/// the input came from memory and external files are refused.
tinygltf::Model loadModelFromBytes(const unsigned char* data, size_t size, const std::string& path,
                                   const std::string& baseDir) {
  if (size == 0) throw InputError(path, "the file is empty");
  if (size >= std::numeric_limits<uint32_t>::max())
    throw InputError(path, "larger than 4 GiB: glTF files that big are not supported");
  const bool binary = size >= 4 && std::memcmp(data, "glTF", 4) == 0;
  if (!binary && extensionOf(path) == "glb")
    throw InputError(path, "not a binary glTF (GLB) file: it does not start with 'glTF'");
  if (binary) {
    checkGlbLayout(data, size, path);
    checkJsonNesting(reinterpret_cast<const char*>(data) + 20, le32(data + 12), path);
  } else {
    checkJsonNesting(reinterpret_cast<const char*>(data), size, path);
  }

  FileAccess access{!baseDir.empty()};
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&skipImage, nullptr);
  loader.SetFsCallbacks({&fsExists, &fsExpand, &fsRead, &fsWrite, &access});
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    const auto n = static_cast<unsigned int>(size);
    ok = binary ? loader.LoadBinaryFromMemory(&model, &err, &warn, data, n, baseDir)
                : loader.LoadASCIIFromString(&model, &err, &warn, reinterpret_cast<const char*>(data), n, baseDir);
  } catch (const std::exception& e) {
    err = e.what();
    ok = false;
  }
  if (!ok) {
    if (err.empty()) err = "unknown error";
    throw InputError(path, std::string("not a valid glTF ") + (binary ? "binary (GLB)" : "file") + ": " +
                               oneLine(err));
  }
  for (const auto& ext : model.extensionsRequired)
    if (ext == "KHR_draco_mesh_compression" || ext == "EXT_meshopt_compression")
      throw InputError(path, "requires the extension " + ext + ", which FaceTransfer cannot decode");
  return model;
}

tinygltf::Model loadModel(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, std::filesystem::exists(path, ec) ? "not a regular file" : "file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) throw InputError(path, "cannot read the file");
  if (static_cast<uint64_t>(size) >= std::numeric_limits<uint32_t>::max())
    throw InputError(path, "larger than 4 GiB: glTF files that big are not supported");
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size)) throw InputError(path, "cannot read the file");
  std::string baseDir = std::filesystem::path(path).parent_path().string();
  if (baseDir.empty()) baseDir = ".";
  return loadModelFromBytes(bytes.data(), bytes.size(), path, baseDir);
}

// ---------------------------------------------------------------------------
// Accessors

const char* typeName(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return "SCALAR";
    case TINYGLTF_TYPE_VEC2: return "VEC2";
    case TINYGLTF_TYPE_VEC3: return "VEC3";
    case TINYGLTF_TYPE_VEC4: return "VEC4";
    case TINYGLTF_TYPE_MAT2: return "MAT2";
    case TINYGLTF_TYPE_MAT3: return "MAT3";
    case TINYGLTF_TYPE_MAT4: return "MAT4";
    default: return "unknown";
  }
}

const char* componentName(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: return "BYTE";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return "UNSIGNED_BYTE";
    case TINYGLTF_COMPONENT_TYPE_SHORT: return "SHORT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return "UNSIGNED_SHORT";
    case TINYGLTF_COMPONENT_TYPE_INT: return "INT";
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return "UNSIGNED_INT";
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return "FLOAT";
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: return "DOUBLE";
    default: return "unknown";
  }
}

size_t componentSize(int ct) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

size_t componentCount(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR: return 1;
    case TINYGLTF_TYPE_VEC2: return 2;
    case TINYGLTF_TYPE_VEC3: return 3;
    default: return 0;  // matrices and VEC4 are never read here
  }
}

/// Which component types a use of an accessor accepts.
enum class Kind {
  Attribute,   ///< FLOAT, or (KHR_mesh_quantization) [U]BYTE / [U]SHORT, normalized or not
  Normalized,  ///< FLOAT, or normalized [U]BYTE / [U]SHORT (animation weights)
  FloatOnly,   ///< FLOAT (animation times)
  Index,       ///< UNSIGNED_BYTE / UNSIGNED_SHORT / UNSIGNED_INT
};

bool allowed(Kind kind, int ct, bool normalized) {
  const bool small = ct == TINYGLTF_COMPONENT_TYPE_BYTE || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                     ct == TINYGLTF_COMPONENT_TYPE_SHORT || ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
  switch (kind) {
    case Kind::Attribute: return ct == TINYGLTF_COMPONENT_TYPE_FLOAT || small;
    case Kind::Normalized: return ct == TINYGLTF_COMPONENT_TYPE_FLOAT || (small && normalized);
    case Kind::FloatOnly: return ct == TINYGLTF_COMPONENT_TYPE_FLOAT;
    case Kind::Index:
      return !normalized && (ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                             ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
                             ct == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  }
  return false;
}

/// One component, dequantized as the glTF spec says for normalized integers.
double decode(const unsigned char* p, int ct, bool normalized) {
  switch (ct) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
      uint8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? v / 255.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: return 0;
  }
}

constexpr size_t kAny = std::numeric_limits<size_t>::max();

/// Reads accessors of one model with every range checked.
class Reader {
public:
  Reader(const tinygltf::Model& m, const std::string& path) : m_(m), path_(path) {
    for (const auto& b : m.buffers) bufferBytes_ += b.data.size();
    // Decoding budget in components: twice the bytes of all buffers (enough
    // for every byte to be decoded once, even at one byte per component),
    // plus room for the zero-filled data of sparse accessors.
    budget_ = 2 * bufferBytes_ + (size_t(1) << 26);
  }

  [[noreturn]] void fail(const std::string& problem) const { throw InputError(path_, problem); }

  /// The values of accessor `ai` as count * components doubles. `use` names
  /// what refers to it ("primitive 0 POSITION"); `expect` is the required
  /// count or kAny.
  std::vector<double> read(int ai, int wantType, Kind kind, const std::string& use, size_t expect,
                           size_t* countOut = nullptr) {
    if (ai < 0 || static_cast<size_t>(ai) >= m_.accessors.size())
      fail(use + ": accessor " + std::to_string(ai) + " does not exist (the file has " +
           str(m_.accessors.size()) + ")");
    const tinygltf::Accessor& a = m_.accessors[static_cast<size_t>(ai)];
    const std::string tag = "accessor " + std::to_string(ai);
    if (a.type != wantType)
      fail(tag + ": is " + typeName(a.type) + ", but " + use + " needs " + typeName(wantType));
    if (!allowed(kind, a.componentType, a.normalized))
      fail(tag + ": component type " + componentName(a.componentType) + (a.normalized ? " (normalized)" : "") +
           " is not allowed for " + use);
    if (a.count == 0) fail(tag + ": count is 0");
    if (expect != kAny && a.count != expect)
      fail(tag + ": count is " + str(a.count) + ", but " + use + " needs " + str(expect));

    const size_t ncomp = componentCount(a.type);
    const size_t csize = componentSize(a.componentType);
    const size_t elem = ncomp * csize;
    const bool normalized = a.normalized && a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT;

    const unsigned char* base = nullptr;
    size_t stride = elem;
    if (a.bufferView >= 0) {
      size_t viewLength = 0;
      base = view(a.bufferView, &viewLength);
      const tinygltf::BufferView& bv = m_.bufferViews[static_cast<size_t>(a.bufferView)];
      if (bv.byteStride != 0) {
        if (bv.byteStride < elem)
          fail("bufferView " + std::to_string(a.bufferView) + ": byteStride " + str(bv.byteStride) +
               " is smaller than the " + str(elem) + "-byte elements of " + tag);
        stride = bv.byteStride;
      }
      // The spec's bound: byteOffset + stride * (count - 1) + elementSize <= byteLength.
      if (a.byteOffset > viewLength || elem > viewLength - a.byteOffset ||
          a.count - 1 > (viewLength - a.byteOffset - elem) / stride)
        fail(tag + ": byteOffset + count*stride exceeds bufferView " + std::to_string(a.bufferView) +
             " (length " + str(viewLength) + ")");
      base += a.byteOffset;
    } else {
      if (!a.sparse.isSparse && expect == kAny)
        fail(tag + ": has neither a bufferView nor sparse values");
      // Zero-filled: only the count bounds it, so bound the count.
      if (expect == kAny && a.count > std::max(bufferBytes_, size_t(1) << 20))
        fail(tag + ": count " + str(a.count) + " without a bufferView is implausible for " +
             str(bufferBytes_) + " bytes of buffers");
    }

    const size_t total = a.count * ncomp;  // bounded by the checks above
    if (total > budget_)
      fail(tag + ": decoding it would exceed the size limit for this file (the file refers to the same "
                 "data implausibly often)");
    budget_ -= total;

    std::vector<double> out(total, 0.0);
    if (base)
      for (size_t i = 0; i < a.count; ++i) {
        const unsigned char* e = base + i * stride;
        for (size_t k = 0; k < ncomp; ++k) out[i * ncomp + k] = decode(e + k * csize, a.componentType, normalized);
      }
    if (a.sparse.isSparse) readSparse(a, tag, ncomp, csize, normalized, out);

    if (a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
      for (size_t i = 0; i < total; ++i)
        if (!std::isfinite(out[i]))
          fail(tag + ": element " + str(i / ncomp) + " is not a finite number (" + std::to_string(out[i]) + ")");
    if (countOut) *countOut = a.count;
    return out;
  }

private:
  /// Checks buffer view `vi` against its buffer; returns its first byte.
  const unsigned char* view(int vi, size_t* length) const {
    if (vi < 0 || static_cast<size_t>(vi) >= m_.bufferViews.size())
      fail("bufferView " + std::to_string(vi) + ": does not exist (the file has " + str(m_.bufferViews.size()) +
           ")");
    const tinygltf::BufferView& bv = m_.bufferViews[static_cast<size_t>(vi)];
    const std::string tag = "bufferView " + std::to_string(vi);
    if (bv.buffer < 0 || static_cast<size_t>(bv.buffer) >= m_.buffers.size())
      fail(tag + ": buffer " + std::to_string(bv.buffer) + " does not exist");
    const auto& data = m_.buffers[static_cast<size_t>(bv.buffer)].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
      fail(tag + ": byteOffset + byteLength exceeds buffer " + std::to_string(bv.buffer) + " (length " +
           str(data.size()) + ")");
    *length = bv.byteLength;
    return data.data() + bv.byteOffset;
  }

  void readSparse(const tinygltf::Accessor& a, const std::string& tag, size_t ncomp, size_t csize,
                  bool normalized, std::vector<double>& out) const {
    const auto& s = a.sparse;
    if (s.count < 1 || static_cast<size_t>(s.count) > a.count)
      fail(tag + ": sparse count " + std::to_string(s.count) + " is not in 1.." + str(a.count));
    const size_t n = static_cast<size_t>(s.count);
    const int ict = s.indices.componentType;
    if (!allowed(Kind::Index, ict, false))
      fail(tag + ": sparse indices have component type " + componentName(ict) +
           " (UNSIGNED_BYTE, UNSIGNED_SHORT or UNSIGNED_INT needed)");
    const size_t isize = componentSize(ict);
    size_t ilen = 0, vlen = 0;
    const unsigned char* ip = view(s.indices.bufferView, &ilen);
    const unsigned char* vp = view(s.values.bufferView, &vlen);
    if (s.indices.byteOffset < 0 || static_cast<size_t>(s.indices.byteOffset) > ilen ||
        n > (ilen - static_cast<size_t>(s.indices.byteOffset)) / isize)
      fail(tag + ": sparse indices exceed bufferView " + std::to_string(s.indices.bufferView) + " (length " +
           str(ilen) + ")");
    const size_t elem = ncomp * csize;
    if (s.values.byteOffset < 0 || static_cast<size_t>(s.values.byteOffset) > vlen ||
        n > (vlen - static_cast<size_t>(s.values.byteOffset)) / elem)
      fail(tag + ": sparse values exceed bufferView " + std::to_string(s.values.bufferView) + " (length " +
           str(vlen) + ")");
    ip += s.indices.byteOffset;
    vp += s.values.byteOffset;
    for (size_t j = 0; j < n; ++j) {
      const double di = decode(ip + j * isize, ict, false);
      if (!(di < static_cast<double>(a.count)))
        fail(tag + ": sparse index " + std::to_string(static_cast<uint64_t>(di)) + " is out of range (count " +
             str(a.count) + ")");
      const size_t idx = static_cast<size_t>(di);
      for (size_t k = 0; k < ncomp; ++k)
        out[idx * ncomp + k] = decode(vp + j * elem + k * csize, a.componentType, normalized);
    }
  }

  const tinygltf::Model& m_;
  const std::string& path_;
  size_t bufferBytes_ = 0;
  size_t budget_ = 0;
};

// ---------------------------------------------------------------------------
// Nodes

Mat4 localTransform(const tinygltf::Node& n, size_t idx, const std::string& path) {
  const std::string tag = "node " + str(idx);
  auto finite = [&](const std::vector<double>& v, const char* what) {
    for (double x : v)
      if (!std::isfinite(x)) throw InputError(path, tag + ": " + what + " is not finite");
  };
  Mat4 M = Mat4::Identity();
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) throw InputError(path, tag + ": matrix has " + str(n.matrix.size()) + " numbers, not 16");
    finite(n.matrix, "matrix");
    M = Eigen::Map<const Mat4>(n.matrix.data());  // glTF matrices are column-major, as Eigen's
    const Eigen::RowVector4d last = M.row(3);
    if ((last - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
      throw InputError(path, tag + ": matrix is not affine (its last row is not 0 0 0 1)");
    M.row(3) << 0, 0, 0, 1;
    return M;
  }
  if (!n.translation.empty()) {
    if (n.translation.size() != 3) throw InputError(path, tag + ": translation needs 3 numbers");
    finite(n.translation, "translation");
    M.block<3, 1>(0, 3) = Vec3(n.translation[0], n.translation[1], n.translation[2]);
  }
  Mat3 L = Mat3::Identity();
  if (!n.rotation.empty()) {
    if (n.rotation.size() != 4) throw InputError(path, tag + ": rotation needs 4 numbers");
    finite(n.rotation, "rotation");
    Eigen::Quaterniond q(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]);  // glTF: x y z w
    if (!(q.norm() > 1e-12)) throw InputError(path, tag + ": rotation quaternion has zero length");
    L = q.normalized().toRotationMatrix();
  }
  if (!n.scale.empty()) {
    if (n.scale.size() != 3) throw InputError(path, tag + ": scale needs 3 numbers");
    finite(n.scale, "scale");
    L = L * Vec3(n.scale[0], n.scale[1], n.scale[2]).asDiagonal();
  }
  M.block<3, 3>(0, 0) = L;
  return M;
}

struct Placement {
  int mesh = -1;
  int node = -1;  ///< -1 when the mesh is used without a node
  Mat4 world = Mat4::Identity();
};

/// The meshes reachable from the default scene (depth first, in order): all
/// of them, or with `firstOnly` the first. Mesh 0 when the file has no scene.
std::vector<Placement> placeMeshes(const tinygltf::Model& m, const std::string& path, bool firstOnly) {
  if (m.meshes.empty()) throw InputError(path, "has no meshes");
  const size_t nn = m.nodes.size();
  std::vector<Placement> found;
  int scene = m.defaultScene >= 0 ? m.defaultScene : (m.scenes.empty() ? -1 : 0);
  if (scene >= 0) {
    if (static_cast<size_t>(scene) >= m.scenes.size())
      throw InputError(path, "scene " + std::to_string(scene) + ": does not exist");
    std::vector<char> seen(nn, 0);
    struct Item {
      int node;
      Mat4 parent;
      std::string from;
    };
    std::vector<Item> stack;
    const auto& roots = m.scenes[static_cast<size_t>(scene)].nodes;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it)
      stack.push_back({*it, Mat4::Identity(), "scene " + std::to_string(scene)});
    while (!stack.empty()) {
      Item item = std::move(stack.back());
      stack.pop_back();
      if (item.node < 0 || static_cast<size_t>(item.node) >= nn)
        throw InputError(path, item.from + ": node " + std::to_string(item.node) + " does not exist");
      const size_t ni = static_cast<size_t>(item.node);
      if (seen[ni])
        throw InputError(path, "node " + str(ni) + ": appears twice in the node hierarchy (a cycle, or two parents)");
      seen[ni] = 1;
      const tinygltf::Node& node = m.nodes[ni];
      const Mat4 world = item.parent * localTransform(node, ni, path);
      if (node.mesh >= 0) {
        if (static_cast<size_t>(node.mesh) >= m.meshes.size())
          throw InputError(path, "node " + str(ni) + ": mesh " + std::to_string(node.mesh) + " does not exist");
        found.push_back({node.mesh, item.node, world});
        if (firstOnly) return found;
      }
      for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
        stack.push_back({*it, world, "node " + str(ni)});
    }
    if (found.empty()) throw InputError(path, "scene " + std::to_string(scene) + ": has no node with a mesh");
    return found;
  }

  // No scene: mesh 0, placed by the first node that uses it, if any.
  Placement pl;
  pl.mesh = 0;
  std::vector<int> parent(nn, -1);
  for (size_t i = 0; i < nn; ++i)
    for (int c : m.nodes[i].children) {
      if (c < 0 || static_cast<size_t>(c) >= nn)
        throw InputError(path, "node " + str(i) + ": child " + std::to_string(c) + " does not exist");
      if (parent[static_cast<size_t>(c)] >= 0 || static_cast<size_t>(c) == i)
        throw InputError(path, "node " + std::to_string(c) + ": has more than one parent");
      parent[static_cast<size_t>(c)] = static_cast<int>(i);
    }
  for (size_t i = 0; i < nn; ++i)
    if (m.nodes[i].mesh == 0) {
      pl.node = static_cast<int>(i);
      size_t steps = 0;
      for (int k = static_cast<int>(i); k >= 0; k = parent[static_cast<size_t>(k)]) {
        if (++steps > nn) throw InputError(path, "node " + str(i) + ": its ancestors form a cycle");
        pl.world = localTransform(m.nodes[static_cast<size_t>(k)], static_cast<size_t>(k), path) * pl.world;
      }
      break;
    }
  return {pl};
}

// ---------------------------------------------------------------------------
// Meshes

struct Loaded {
  Mesh mesh;
  std::vector<Points> targets;  ///< empty unless asked for
  std::string meshTag;          ///< "mesh 2" for messages
  const tinygltf::Mesh* gmesh = nullptr;
  Placement placement;
};

const char* modeName(int mode) {
  switch (mode) {
    case TINYGLTF_MODE_POINTS: return "POINTS";
    case TINYGLTF_MODE_LINE: return "LINES";
    case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
    case TINYGLTF_MODE_LINE_STRIP: return "LINE_STRIP";
    case TINYGLTF_MODE_TRIANGLES: return "TRIANGLES";
    case TINYGLTF_MODE_TRIANGLE_STRIP: return "TRIANGLE_STRIP";
    case TINYGLTF_MODE_TRIANGLE_FAN: return "TRIANGLE_FAN";
    default: return "unknown";
  }
}

int attribute(const tinygltf::Primitive& p, const char* name) {
  const auto it = p.attributes.find(name);
  return it == p.attributes.end() ? -1 : it->second;
}

Loaded loadMesh(const tinygltf::Model& m, const std::string& path, bool withTargets) {
  // A base's poses are one mesh's morph targets; a target is every mesh of
  // the scene (face, teeth, eyes and lashes are often meshes of their own),
  // merged in scene order with their transforms baked.
  const std::vector<Placement> placements = placeMeshes(m, path, withTargets);
  Loaded out;
  out.placement = placements.front();
  out.gmesh = &m.meshes[static_cast<size_t>(out.placement.mesh)];
  out.meshTag = "mesh " + std::to_string(out.placement.mesh);
  Reader reader(m, path);
  Mesh& mesh = out.mesh;
  mesh.name = path;
  bool anyUV = false, anyNormal = false;
  for (const Placement& pl : placements)
    for (const auto& p : m.meshes[static_cast<size_t>(pl.mesh)].primitives) {
      anyUV |= attribute(p, "TEXCOORD_0") >= 0;
      anyNormal |= attribute(p, "NORMAL") >= 0;
    }

  for (const Placement& placement : placements) {
    const tinygltf::Mesh& gm = m.meshes[static_cast<size_t>(placement.mesh)];
    const std::string meshTag = "mesh " + std::to_string(placement.mesh);
    if (gm.primitives.empty()) throw InputError(path, meshTag + ": has no primitives");

    const Mat4& W = placement.world;
    const Mat3 L = W.block<3, 3>(0, 0);
    const Vec3 t = W.block<3, 1>(0, 3);
    const double det = L.determinant();
    // Normals go by the inverse transpose; the cofactor matrix is det times it
    // and exists even for a singular transform. Its sign is fixed below.
    Mat3 N;
    N.col(0) = L.col(1).cross(L.col(2));
    N.col(1) = L.col(2).cross(L.col(0));
    N.col(2) = L.col(0).cross(L.col(1));
    if (det < 0) N = -N;
    const bool mirrored = det < 0;

    // Kept for writeGltf to put the node back; a singular transform has
    // flattened the mesh beyond recovery, so there is nothing to put back,
    // and meshes merged from several nodes have no one transform.
    if (placements.size() == 1 && placement.node >= 0 && std::abs(det) > 1e-12 * std::pow(L.norm(), 3))
      mesh.nodeTransform = W;
    const size_t ntargets = gm.primitives[0].targets.size();
    if (withTargets) out.targets.resize(ntargets);

    // Primitives with identical vertex accessors share their vertices.
    std::map<std::vector<int>, size_t> offsetOf;
    for (size_t pi = 0; pi < gm.primitives.size(); ++pi) {
      const tinygltf::Primitive& p = gm.primitives[pi];
      const std::string ptag = "primitive " + str(pi);
      if (p.mode != TINYGLTF_MODE_TRIANGLES)
        throw InputError(path, meshTag + " " + ptag + ": mode " + std::to_string(p.mode) + " (" +
                                   modeName(p.mode) + ") is not supported, only TRIANGLES (4)");
      if (p.targets.size() != ntargets)
        throw InputError(path, meshTag + " " + ptag + ": has " + str(p.targets.size()) +
                                   " morph targets, but primitive 0 has " + str(ntargets));
      const int posA = attribute(p, "POSITION");
      if (posA < 0) throw InputError(path, meshTag + " " + ptag + ": has no POSITION attribute");
      const int nrmA = attribute(p, "NORMAL"), uvA = attribute(p, "TEXCOORD_0");
      std::vector<int> key{posA, nrmA, uvA};
      for (const auto& tg : p.targets) {
        const auto it = tg.find("POSITION");
        key.push_back(it == tg.end() ? -1 : it->second);
      }

      size_t n = 0;
      size_t offset = mesh.positions.size();
      const auto known = offsetOf.find(key);
      if (known != offsetOf.end()) {
        offset = known->second;
        n = m.accessors[static_cast<size_t>(posA)].count;  // already read and checked
      } else {
        const auto pos = reader.read(posA, TINYGLTF_TYPE_VEC3, Kind::Attribute, ptag + " POSITION", kAny, &n);
        if (offset + n > static_cast<size_t>(std::numeric_limits<int>::max()))
          throw InputError(path, meshTag + ": more vertices than FaceTransfer can index");
        offsetOf.emplace(key, offset);
        for (size_t i = 0; i < n; ++i)
          mesh.positions.push_back(L * Vec3(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2]) + t);
        if (anyNormal) {
          mesh.normals.resize(offset + n, Vec3::Zero());
          if (nrmA >= 0) {
            const auto nrm = reader.read(nrmA, TINYGLTF_TYPE_VEC3, Kind::Attribute, ptag + " NORMAL", n);
            for (size_t i = 0; i < n; ++i) {
              Vec3 v = N * Vec3(nrm[3 * i], nrm[3 * i + 1], nrm[3 * i + 2]);
              const double len = v.norm();
              mesh.normals[offset + i] = len > 0 ? Vec3(v / len) : v;
            }
          }
        }
        if (anyUV) {
          mesh.uvs.resize(offset + n, Vec2::Zero());
          if (uvA >= 0) {
            const auto uv = reader.read(uvA, TINYGLTF_TYPE_VEC2, Kind::Attribute, ptag + " TEXCOORD_0", n);
            for (size_t i = 0; i < n; ++i) mesh.uvs[offset + i] = Vec2(uv[2 * i], 1.0 - uv[2 * i + 1]);
          }
        }
        if (withTargets)
          for (size_t k = 0; k < ntargets; ++k) {
            Points& dst = out.targets[k];
            dst.resize(offset + n, Vec3::Zero());
            const int ta = key[3 + k];
            if (ta < 0) continue;  // this target leaves the primitive alone
            const auto d = reader.read(ta, TINYGLTF_TYPE_VEC3, Kind::Attribute,
                                       ptag + " morph target " + str(k) + " POSITION", n);
            for (size_t i = 0; i < n; ++i) dst[offset + i] = L * Vec3(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
          }
      }

      std::vector<double> idx;
      size_t ni = n;
      if (p.indices >= 0)
        idx = reader.read(p.indices, TINYGLTF_TYPE_SCALAR, Kind::Index, ptag + " indices", kAny, &ni);
      if (ni % 3 != 0)
        throw InputError(path, meshTag + " " + ptag + ": " + str(ni) + (p.indices >= 0 ? " indices" : " vertices") +
                                   " do not make whole triangles");
      const bool hasUV = uvA >= 0, hasN = nrmA >= 0;
      for (size_t c = 0; c < ni; c += 3) {
        int v[3];
        for (int k = 0; k < 3; ++k) {
          const double x = idx.empty() ? static_cast<double>(c + k) : idx[c + k];
          if (!(x < static_cast<double>(n)))
            throw InputError(path, meshTag + " " + ptag + ": index " + std::to_string(static_cast<uint64_t>(x)) +
                                       " (at " + str(c + k) + ") is out of range (" + str(n) + " vertices)");
          v[k] = static_cast<int>(offset + static_cast<size_t>(x));
        }
        if (mirrored) std::swap(v[1], v[2]);
        for (int k = 0; k < 3; ++k) {
          mesh.polyVerts.push_back(v[k]);
          if (anyUV) mesh.polyUV.push_back(hasUV ? v[k] : -1);
          if (anyNormal) mesh.polyNormal.push_back(hasN ? v[k] : -1);
        }
        mesh.polyStart.push_back(static_cast<int>(mesh.polyVerts.size()));
      }
    }
  }
  return out;
}

std::vector<std::string> targetNames(const tinygltf::Mesh& gm, size_t count) {
  std::vector<std::string> names(count);
  const tinygltf::Value* list = nullptr;
  if (gm.extras.IsObject() && gm.extras.Has("targetNames") && gm.extras.Get("targetNames").IsArray())
    list = &gm.extras.Get("targetNames");
  for (size_t i = 0; i < count; ++i) {
    if (list && i < list->ArrayLen()) {
      const tinygltf::Value& v = list->Get(static_cast<int>(i));
      if (v.IsString() && !v.Get<std::string>().empty()) names[i] = v.Get<std::string>();
    }
    if (names[i].empty()) names[i] = "target_" + str(i);
    // Poses are looked up by name: keep names unique.
    if (std::find(names.begin(), names.begin() + static_cast<std::ptrdiff_t>(i), names[i]) !=
        names.begin() + static_cast<std::ptrdiff_t>(i))
      names[i] += "_" + str(i);
  }
  return names;
}

std::vector<Sequence> weightAnimations(const tinygltf::Model& m, const std::string& path, int node,
                                       size_t ntargets) {
  std::vector<Sequence> out;
  if (node < 0) return out;
  Reader reader(m, path);
  for (size_t ai = 0; ai < m.animations.size(); ++ai) {
    const tinygltf::Animation& anim = m.animations[ai];
    auto drives = [&](const tinygltf::AnimationChannel& ch) {
      return ch.target_node == node && ch.target_path == "weights";
    };
    const auto channels = std::count_if(anim.channels.begin(), anim.channels.end(), drives);
    for (size_t ci = 0; ci < anim.channels.size(); ++ci) {
      const tinygltf::AnimationChannel& ch = anim.channels[ci];
      if (!drives(ch)) continue;
      const std::string tag = "animation " + str(ai) + " channel " + str(ci);
      if (ch.sampler < 0 || static_cast<size_t>(ch.sampler) >= anim.samplers.size())
        throw InputError(path, tag + ": sampler " + std::to_string(ch.sampler) + " does not exist");
      const tinygltf::AnimationSampler& s = anim.samplers[static_cast<size_t>(ch.sampler)];
      const std::string stag = "animation " + str(ai) + " sampler " + std::to_string(ch.sampler);
      Sequence seq;
      if (s.interpolation == "LINEAR")
        seq.interpolation = Sequence::Interpolation::Linear;
      else if (s.interpolation == "STEP")
        seq.interpolation = Sequence::Interpolation::Step;
      else if (s.interpolation == "CUBICSPLINE")
        seq.interpolation = Sequence::Interpolation::CubicSpline;
      else
        throw InputError(path, stag + ": interpolation '" + s.interpolation + "' is not supported");
      const bool cubic = seq.interpolation == Sequence::Interpolation::CubicSpline;

      size_t keys = 0;
      seq.times = reader.read(s.input, TINYGLTF_TYPE_SCALAR, Kind::FloatOnly, stag + " input", kAny, &keys);
      for (size_t k = 1; k < keys; ++k)
        if (!(seq.times[k] > seq.times[k - 1]))
          throw InputError(path, stag + ": input times are not strictly increasing (key " + str(k) + ")");
      const size_t perKey = ntargets * (cubic ? 3 : 1);
      const auto values =
          reader.read(s.output, TINYGLTF_TYPE_SCALAR, Kind::Normalized, stag + " output", keys * perKey);
      seq.weights.assign(keys, std::vector<double>(ntargets, 0.0));
      // CUBICSPLINE keys hold in-tangents, values, out-tangents: keep the values.
      const size_t skip = cubic ? ntargets : 0;
      for (size_t k = 0; k < keys; ++k)
        for (size_t j = 0; j < ntargets; ++j) seq.weights[k][j] = values[k * perKey + skip + j];
      seq.name = anim.name.empty() ? "animation_" + str(ai) : anim.name;
      if (channels > 1) seq.name += "_" + str(ci);
      out.push_back(std::move(seq));
    }
  }
  return out;
}

// ---------------------------------------------------------------------------
// Writing

class Builder {
public:
  tinygltf::Model model;

  Builder() { model.buffers.emplace_back(); }

  int view(const void* bytes, size_t length, int target) {
    auto& data = model.buffers[0].data;
    data.resize((data.size() + 3) / 4 * 4, 0);  // 4-byte alignment of every view
    tinygltf::BufferView bv;
    bv.buffer = 0;
    bv.byteOffset = data.size();
    bv.byteLength = length;
    bv.target = target;
    const auto* p = static_cast<const unsigned char*>(bytes);
    data.insert(data.end(), p, p + length);
    model.bufferViews.push_back(bv);
    return static_cast<int>(model.bufferViews.size()) - 1;
  }

  /// A FLOAT accessor over its own buffer view; min/max when asked.
  int floats(const std::vector<float>& v, int type, int target, bool bounds) {
    const size_t nc = componentCount(type);
    tinygltf::Accessor a;
    a.bufferView = view(v.data(), v.size() * sizeof(float), target);
    a.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    a.type = type;
    a.count = v.size() / nc;
    if (bounds) {
      a.minValues.assign(nc, std::numeric_limits<double>::infinity());
      a.maxValues.assign(nc, -std::numeric_limits<double>::infinity());
      for (size_t i = 0; i < v.size(); ++i) {
        a.minValues[i % nc] = std::min(a.minValues[i % nc], static_cast<double>(v[i]));
        a.maxValues[i % nc] = std::max(a.maxValues[i % nc], static_cast<double>(v[i]));
      }
    }
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  }

  template <typename T>
  int indices(const std::vector<T>& v, int componentType) {
    tinygltf::Accessor a;
    a.bufferView = view(v.data(), v.size() * sizeof(T), TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    a.componentType = componentType;
    a.type = TINYGLTF_TYPE_SCALAR;
    a.count = v.size();
    model.accessors.push_back(a);
    return static_cast<int>(model.accessors.size()) - 1;
  }
};

/// glTF is UTF-8 and tinygltf's serializer throws on anything else; pose
/// names come from file names, which may be any bytes. Invalid bytes become
/// U+FFFD, as file managers show them.
std::string validUtf8(const std::string& s) {
  using nlohmann::json;
  return json::parse(json(s).dump(-1, ' ', false, json::error_handler_t::replace)).get<std::string>();
}

/// Narrows to float, refusing what float cannot hold.
float toFloat(double x, const std::string& path, const std::string& what) {
  const float f = static_cast<float>(x);
  if (!std::isfinite(f)) throw InputError(path, what + " is not a finite number in single precision");
  return f;
}

std::vector<float> packVec3(const Points& p, const std::string& path, const std::string& what) {
  std::vector<float> out;
  out.reserve(p.size() * 3);
  for (size_t i = 0; i < p.size(); ++i)
    for (int k = 0; k < 3; ++k) out.push_back(toFloat(p[i][k], path, what + ", vertex " + str(i)));
  return out;
}

/// Sets the node's transform: TRS when `T` is a rotation and a per-axis
/// scale (a mirror as one negative scale) to within rounding, as most tools
/// expect; else the matrix itself (a shear has no TRS form). The identity
/// writes nothing.
void setNodeTransform(tinygltf::Node& node, const Mat4& T) {
  if (T == Mat4::Identity()) return;
  const Mat3 A = T.block<3, 3>(0, 0);
  const Vec3 t = T.block<3, 1>(0, 3);
  Vec3 scale = A.colwise().norm().transpose();
  if (A.determinant() < 0) scale.x() = -scale.x();
  const double tol = 1e-9 * std::max(1.0, A.cwiseAbs().maxCoeff());
  bool trs = scale.cwiseAbs().minCoeff() > 0;
  Mat3 R = Mat3::Identity();
  if (trs) {
    R = A * scale.cwiseInverse().asDiagonal();
    trs = (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() < 1e-9 && R.determinant() > 0;
  }
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // the same rotation; w >= 0 for stable output
  if (trs) trs = (q.toRotationMatrix() * scale.asDiagonal() - A).cwiseAbs().maxCoeff() <= tol;
  if (!trs) {
    node.matrix.assign(T.data(), T.data() + 16);  // column-major, as glTF's
    return;
  }
  if (t != Vec3::Zero()) node.translation = {t.x(), t.y(), t.z()};
  if (q.vec() != Vec3::Zero()) node.rotation = {q.x(), q.y(), q.z(), q.w()};
  if (scale != Vec3::Ones()) node.scale = {scale.x(), scale.y(), scale.z()};
}

}  // namespace

// ---------------------------------------------------------------------------

namespace {

BaseModel baseFromModel(const tinygltf::Model& model, const std::string& path) {
  Loaded l = loadMesh(model, path, true);
  if (l.targets.empty()) throw InputError(path, "has no morph targets: a base needs blendshapes");
  BaseModel base;
  const auto names = targetNames(*l.gmesh, l.targets.size());
  for (size_t k = 0; k < l.targets.size(); ++k) base.poses.push_back({names[k], std::move(l.targets[k])});
  base.sequences = weightAnimations(model, path, l.placement.node, base.poses.size());
  base.neutral = std::move(l.mesh);
  return base;
}

const unsigned char* bytesOf(const std::string& s) { return reinterpret_cast<const unsigned char*>(s.data()); }

}  // namespace

Mesh readGltfMesh(const std::string& path) { return loadMesh(loadModel(path), path, false).mesh; }

BaseModel readGltfBase(const std::string& path) { return baseFromModel(loadModel(path), path); }

Mesh parseGltfMesh(const std::string& bytes, const std::string& name) {
  return loadMesh(loadModelFromBytes(bytesOf(bytes), bytes.size(), name, ""), name, false).mesh;
}

BaseModel parseGltfBase(const std::string& bytes, const std::string& name) {
  return baseFromModel(loadModelFromBytes(bytesOf(bytes), bytes.size(), name, ""), name);
}

void writeGltf(const std::string& path, const Mesh& mesh, const Points& neutral,
               const std::vector<std::string>& targetNames, const std::vector<Points>& targets,
               const WeightsAnimation* animation, const GltfWriteOptions& options) {
  const std::string ext = extensionOf(path);
  if (ext != "glb" && ext != "gltf")
    throw InputError(path, "unknown glTF extension '." + ext + "' (use .glb or .gltf)");
  const bool binary = ext == "glb";
  const size_t n = mesh.vertexCount();
  if (n == 0) throw InputError(path, "the mesh has no vertices");
  if (neutral.size() != n)
    throw InputError(path, "neutral has " + str(neutral.size()) + " positions for " + str(n) + " vertices");
  if (n >= std::numeric_limits<uint32_t>::max()) throw InputError(path, "too many vertices for glTF");
  if (targetNames.size() != targets.size())
    throw InputError(path, str(targetNames.size()) + " target names for " + str(targets.size()) + " targets");
  for (size_t k = 0; k < targets.size(); ++k)
    if (targets[k].size() != n)
      throw InputError(path, "target '" + targetNames[k] + "' has " + str(targets[k].size()) + " displacements for " +
                                 str(n) + " vertices");
  for (int v : mesh.polyVerts)
    if (v < 0 || static_cast<size_t>(v) >= n)
      throw InputError(path, "a polygon refers to vertex " + std::to_string(v) + " of " + str(n));

  // Everything written is in the node's local space: positions through the
  // inverse transform, displacements through the inverse of its linear part.
  Mat4 T = Mat4::Identity();
  if (mesh.nodeTransform) {
    T = *mesh.nodeTransform;
    if (!T.allFinite() || (T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
      throw InputError(path, "the mesh's node transform is not a finite affine matrix");
  }
  const Mat3 A = T.block<3, 3>(0, 0);
  const Vec3 shift = T.block<3, 1>(0, 3);
  const double det = A.determinant();
  if (!(std::abs(det) > 1e-12 * std::pow(A.norm(), 3)))
    throw InputError(path, "the mesh's node transform is singular: local coordinates cannot be written");
  const Mat3 Ainv = A.inverse();
  const bool identity = T == Mat4::Identity();
  Points local = neutral;
  std::vector<Points> localTargets;
  if (!identity) {
    for (auto& p : local) p = Ainv * (p - shift);
    localTargets = targets;
    for (auto& d : localTargets)
      for (auto& v : d) v = Ainv * v;
  }
  const std::vector<Points>& deltas = identity ? targets : localTargets;

  Builder b;
  tinygltf::Model& model = b.model;
  model.asset.version = "2.0";
  model.asset.generator = "FaceTransfer";

  Mesh geo;  // the mesh's polygons at the neutral positions, for triangles and normals
  geo.positions = neutral;
  geo.polyStart = mesh.polyStart;
  geo.polyVerts = mesh.polyVerts;
  Triangulation tri = triangulate(geo);
  if (tri.tris.empty()) throw InputError(path, "the mesh has no non-degenerate triangles to write");
  // A mirroring node makes renderers flip the winding, so the corners are
  // reversed to keep the outward side (the inverse of what reading does).
  if (det < 0)
    for (auto& t : tri.tris) std::swap(t[1], t[2]);

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] =
      b.floats(packVec3(local, path, "neutral position"), TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
  // Face normals of the local triangles (reversed under a mirror) go to the
  // world's outward normals by the node's inverse transpose, as renderers
  // transform NORMAL, so computing them locally is the inverse transpose.
  const Points restNormals = vertexNormals(local, tri.tris);
  prim.attributes["NORMAL"] =
      b.floats(packVec3(restNormals, path, "normal"), TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  if (mesh.hasUV()) {
    // glTF has one UV per vertex; the mesh has one per corner. Each vertex
    // takes the UV of its first corner, so a UV seam (a vertex with two UVs)
    // keeps only one of them: vertices are never split, to keep their order.
    std::vector<float> uv(2 * n, 0.0f);
    std::vector<char> have(n, 0);
    for (size_t c = 0; c < mesh.polyVerts.size() && c < mesh.polyUV.size(); ++c) {
      const size_t v = static_cast<size_t>(mesh.polyVerts[c]);
      const int t = mesh.polyUV[c];
      if (have[v] || t < 0 || static_cast<size_t>(t) >= mesh.uvs.size()) continue;
      have[v] = 1;
      uv[2 * v] = toFloat(mesh.uvs[static_cast<size_t>(t)].x(), path, "UV " + std::to_string(t));
      uv[2 * v + 1] = toFloat(1.0 - mesh.uvs[static_cast<size_t>(t)].y(), path, "UV " + std::to_string(t));
    }
    prim.attributes["TEXCOORD_0"] = b.floats(uv, TINYGLTF_TYPE_VEC2, TINYGLTF_TARGET_ARRAY_BUFFER, false);
  }
  // USHORT indices stop below 65535, the primitive restart value.
  if (n < 65535) {
    std::vector<uint16_t> idx;
    idx.reserve(tri.tris.size() * 3);
    for (const auto& t : tri.tris)
      for (int v : t) idx.push_back(static_cast<uint16_t>(v));
    prim.indices = b.indices(idx, TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  } else {
    std::vector<uint32_t> idx;
    idx.reserve(tri.tris.size() * 3);
    for (const auto& t : tri.tris)
      for (int v : t) idx.push_back(static_cast<uint32_t>(v));
    prim.indices = b.indices(idx, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT);
  }
  Points deformed(n);
  for (size_t k = 0; k < targets.size(); ++k) {
    const std::string what = "target '" + targetNames[k] + "'";
    std::map<std::string, int> attrs;
    attrs["POSITION"] =
        b.floats(packVec3(deltas[k], path, what), TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, true);
    if (options.normalDeltas) {
      // The rest triangulation on the deformed positions: the same triangles
      // the renderer blends, so at weight 1 it gets the deformed normal.
      for (size_t v = 0; v < n; ++v) deformed[v] = local[v] + deltas[k][v];
      Points delta = vertexNormals(deformed, tri.tris);
      for (size_t v = 0; v < n; ++v) delta[v] -= restNormals[v];
      attrs["NORMAL"] =
          b.floats(packVec3(delta, path, what + " normal"), TINYGLTF_TYPE_VEC3, TINYGLTF_TARGET_ARRAY_BUFFER, false);
    }
    prim.targets.push_back(std::move(attrs));
  }

  std::string stem = validUtf8(std::filesystem::path(mesh.name).stem().string());
  if (stem.empty()) stem = "FaceTransfer";
  tinygltf::Mesh gm;
  gm.name = stem;
  gm.primitives.push_back(std::move(prim));
  if (!targets.empty()) {
    gm.weights.assign(targets.size(), 0.0);
    tinygltf::Value::Array names;
    for (const auto& s : targetNames) names.emplace_back(validUtf8(s));
    tinygltf::Value::Object extras;
    extras["targetNames"] = tinygltf::Value(std::move(names));
    gm.extras = tinygltf::Value(std::move(extras));
  }
  model.meshes.push_back(std::move(gm));

  tinygltf::Node node;
  node.name = stem;
  node.mesh = 0;
  setNodeTransform(node, T);
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  if (animation) {
    const auto& A = *animation;
    if (targets.empty()) throw InputError(path, "an animation of the morph weights needs morph targets");
    if (A.times.empty()) throw InputError(path, "the animation has no keys");
    if (A.weights.size() != A.times.size())
      throw InputError(path, "the animation has " + str(A.weights.size()) + " weight keys for " + str(A.times.size()) +
                                 " times");
    std::vector<float> times, weights;
    times.reserve(A.times.size());
    weights.reserve(A.times.size() * targets.size());
    for (size_t k = 0; k < A.times.size(); ++k) {
      const std::string key = "animation key " + str(k);
      times.push_back(toFloat(A.times[k], path, key + " time"));
      if (times.back() < 0) throw InputError(path, key + ": time is negative");
      if (k > 0 && !(times[k] > times[k - 1]))
        throw InputError(path, key + ": times must increase (in single precision)");
      if (A.weights[k].size() != targets.size())
        throw InputError(path, key + ": has " + str(A.weights[k].size()) + " weights for " + str(targets.size()) +
                                   " targets");
      for (double w : A.weights[k]) weights.push_back(toFloat(w, path, key + " weight"));
    }
    tinygltf::Animation anim;
    anim.name = validUtf8(A.name);
    tinygltf::AnimationSampler s;
    s.input = b.floats(times, TINYGLTF_TYPE_SCALAR, 0, true);
    s.output = b.floats(weights, TINYGLTF_TYPE_SCALAR, 0, false);
    s.interpolation = A.step ? "STEP" : "LINEAR";
    anim.samplers.push_back(s);
    tinygltf::AnimationChannel ch;
    ch.sampler = 0;
    ch.target_node = 0;
    ch.target_path = "weights";
    anim.channels.push_back(ch);
    model.animations.push_back(std::move(anim));
  }

  auto& data = model.buffers[0].data;
  data.resize((data.size() + 3) / 4 * 4, 0);
  // GLB lengths are 32-bit, and so is tinygltf's base64 encoder.
  if (data.size() >= (uint64_t(1) << 31)) throw InputError(path, "too much data for one glTF buffer (2 GiB)");

  std::ostringstream serialized;
  tinygltf::TinyGLTF writer;
  if (!writer.WriteGltfSceneToStream(&model, serialized, !binary, binary))
    throw InputError(path, "could not serialize the glTF");
  const std::string bytes = serialized.str();
  writeFileAtomic(path, [&](std::ostream& os) { os.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

}  // namespace ft
