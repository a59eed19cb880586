// Format dispatch. PLY, OFF and STL go through OpenMesh's readers; OBJ has its
// own reader (obj_io.cpp) and glTF goes through tinygltf (gltf_io.cpp).
#include "facetransfer/error.h"
#include "facetransfer/gltf_io.h"
#include "facetransfer/io.h"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cctype>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace ft {
namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
  typedef OpenMesh::Vec3d Normal;
};
using OMPoly = OpenMesh::PolyMesh_ArrayKernelT<DoubleTraits>;

// What a PLY or OFF header announces. OpenMesh reserves memory for these
// counts before it reads one element (`element vertex 999999999999` asks for
// terabytes), loops forever on a PLY header without end_header, silently
// drops faces it cannot use, and duplicates vertices to read non-manifold
// faces, so the header is checked first and the result against it after.
struct Announced {
  long long vertices = -1, faces = -1;
};

[[noreturn]] void headerFail(const std::string& path, const std::string& what) { throw InputError(path, what); }

long long parseCount(const std::string& tok, const std::string& path, const std::string& what) {
  if (tok.empty() || tok.size() > 18 || tok.find_first_not_of("0123456789") != std::string::npos)
    headerFail(path, what + ": count '" + tok + "' is not a whole number below 10^18");
  const long long n = std::stoll(tok);
  if (n > INT_MAX) headerFail(path, what + ": count " + tok + " is more than FaceTransfer can index");
  return n;
}

void checkFits(const std::string& path, const std::string& what, long long count, long long minBytes,
               long long available) {
  if (minBytes > 0 && count > (available + 1) / minBytes)
    headerFail(path, what + ": " + std::to_string(count) + " announced, but the " + std::to_string(available) +
                         " bytes after the header can hold at most " + std::to_string((available + 1) / minBytes));
}

std::string readHead(const std::string& path, size_t limit) {
  std::ifstream in(path, std::ios::binary);
  std::string head(limit, '\0');
  in.read(head.data(), static_cast<std::streamsize>(limit));
  head.resize(static_cast<size_t>(in.gcount()));
  return head;
}

// OpenMesh 9's PLY header parser crashes (SEGV) on a property line before
// any element, and loops forever on other malformed headers ("end_header"
// inside a line, a property without a name, a version other than 1.0, bytes
// outside ASCII), all found by fuzz_openmesh: so a header passes only if
// every line is well formed.
Announced checkPlyHeader(const std::string& path, long long fileSize) {
  const std::string head = readHead(path, 1 << 16);
  bool ascii = true, ended = false;
  struct Element {
    std::string name;
    long long count = 0, minBytes = 0;
  };
  std::vector<Element> elements;
  size_t lineNo = 0, pos = 0;
  std::string at;
  auto scalarSize = [&](const std::string& t) -> long long {
    if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
    if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
    if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
    if (t == "double" || t == "float64") return 8;
    headerFail(path, at + "unknown property type '" + t + "'");
  };
  while (!ended) {
    const size_t nl = head.find('\n', pos);
    if (nl == std::string::npos) headerFail(path, "PLY header has no end_header line (in its first 64 KiB)");
    std::istringstream w(head.substr(pos, nl - pos));
    pos = nl + 1;
    at = "PLY header line " + std::to_string(++lineNo) + ": ";
    std::vector<std::string> t;
    for (std::string x; w >> x;) t.push_back(x);
    const std::string key = t.empty() ? std::string() : t[0];
    const bool printable = std::all_of(t.begin(), t.end(), [](const std::string& x) {
      return std::all_of(x.begin(), x.end(), [](char c) { return c > ' ' && c < 127; });
    });
    if (!printable && key != "comment" && key != "obj_info")
      headerFail(path, at + "not a PLY header line: it holds binary bytes");
    if (lineNo == 1) {
      if (key != "ply" || t.size() != 1) headerFail(path, at + "a PLY file starts with a line 'ply'");
    } else if (key == "end_header" && t.size() == 1) {
      ended = true;
    } else if (key == "format" && t.size() == 3) {
      if (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian")
        headerFail(path, at + "unknown format '" + t[1] + "'");
      if (t[2] != "1.0") headerFail(path, at + "PLY version '" + t[2] + "' (only 1.0 exists)");
      ascii = t[1] == "ascii";
    } else if (key == "comment" || key == "obj_info") {
    } else if (key == "element" && t.size() == 3) {
      elements.push_back({t[1], parseCount(t[2], path, "PLY element '" + t[1] + "'"), 0});
    } else if (key == "property" && elements.empty()) {
      headerFail(path, at + "a property before any element");
    } else if (key == "property" && t.size() == 3 && t[1] != "list") {
      const long long size = scalarSize(t[1]);
      elements.back().minBytes += ascii ? 2 : size;
    } else if (key == "property" && t.size() == 5 && t[1] == "list") {
      const long long countSize = scalarSize(t[2]);
      scalarSize(t[3]);
      elements.back().minBytes += ascii ? 2 : countSize;
    } else {
      headerFail(path, at + "not a PLY header line: '" + (key.empty() ? std::string("(empty)") : key) +
                           (t.size() > 1 ? " ..." : "") + "'");
    }
  }
  Announced a;
  long long left = fileSize - static_cast<long long>(pos);
  for (const auto& e : elements) {
    checkFits(path, "PLY element '" + e.name + "'", e.count, e.minBytes, left);
    left -= e.count * e.minBytes;
    if (e.name == "vertex") a.vertices = e.count;
    if (e.name == "face") a.faces = e.count;
  }
  return a;
}

// OpenMesh 9's OFF reader takes the magic word from the first few bytes and
// the counts from the next line, whatever the rest of the first line holds
// (fuzz_openmesh found "OFF<garbage>" asking for 90 billion vertices), and it
// misreads '#' comments: so the first line must be the magic word alone and
// the counts must follow it directly.
Announced checkOffHeader(const std::string& path, long long fileSize) {
  const std::string head = readHead(path, 1 << 16);
  const size_t nl = head.find('\n');
  std::istringstream first(head.substr(0, nl == std::string::npos ? head.size() : nl));
  std::vector<std::string> t;
  for (std::string x; first >> x;) t.push_back(x);
  const std::string magic = t.empty() ? std::string() : t[0];
  const size_t off = magic.size() >= 3 ? magic.size() - 3 : std::string::npos;
  const bool known = off != std::string::npos && magic.compare(off, 3, "OFF") == 0 &&
                     magic.find_first_not_of("STCN4n") >= off;
  if (!known) headerFail(path, "OFF header: the first line must be OFF (or COFF, NOFF, 4OFF, STOFF, nOFF, ...)");
  const bool binary = t.size() == 2 && t[1] == "BINARY";
  if (t.size() > (binary ? 2u : 1u))
    headerFail(path, "OFF header: the counts must be on the line after '" + magic + "', and the line holds nothing else");
  size_t p = nl == std::string::npos ? head.size() : nl + 1;
  Announced a;
  if (binary) {
    // Either byte order's reading could be OpenMesh's: bound the smaller.
    if (p + 12 > head.size()) headerFail(path, "OFF header: binary counts are missing");
    long long nv = LLONG_MAX, nf = LLONG_MAX;
    for (bool swap : {false, true}) {
      uint32_t c[2];
      std::memcpy(c, head.data() + p, 8);
      if (swap)
        for (auto& x : c) x = __builtin_bswap32(x);
      nv = std::min<long long>(nv, c[0]);
      nf = std::min<long long>(nf, c[1]);
    }
    const long long body = fileSize - static_cast<long long>(p + 12);
    checkFits(path, "OFF vertices", nv, 12, body);
    checkFits(path, "OFF faces", nf, 4, body - nv * 12);
    a.vertices = nv;
    a.faces = nf;
    return a;
  }
  auto token = [&]() {
    while (p < head.size() && std::isspace(static_cast<unsigned char>(head[p]))) ++p;
    if (p < head.size() && head[p] == '#')
      headerFail(path, "OFF header: '#' comments before the counts are not supported (remove them)");
    const size_t b = p;
    while (p < head.size() && !std::isspace(static_cast<unsigned char>(head[p]))) ++p;
    return head.substr(b, p - b);
  };
  if (magic.find('n') < off) token();  // nOFF: the dimension comes first
  a.vertices = parseCount(token(), path, "OFF vertex count");
  a.faces = parseCount(token(), path, "OFF face count");
  token();  // the edge count, which nothing uses
  const long long body = fileSize - static_cast<long long>(p);
  checkFits(path, "OFF vertices", a.vertices, 6, body);
  checkFits(path, "OFF faces", a.faces, 2, body - a.vertices * 6);
  return a;
}

Mesh readWithOpenMesh(const std::string& path) {
  const std::string ext = extensionOf(path);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path, "not a regular file");
  const auto fileSize = static_cast<long long>(std::filesystem::file_size(path, ec));
  if (ec || fileSize == 0) throw InputError(path, "the file is empty");
  Announced announced;
  if (ext == "ply") announced = checkPlyHeader(path, fileSize);
  if (ext == "off") announced = checkOffHeader(path, fileSize);

  // OpenMesh writes its complaints to stdout/stderr; ours are the ones
  // thrown below, one line each, as the CLI promises.
  static const bool quiet = [] {
    omerr().disable();
    omlog().disable();
    omout().disable();
    return true;
  }();
  (void)quiet;
  OMPoly om;
  OpenMesh::IO::Options opt;
  bool ok = false;
  try {
    ok = OpenMesh::IO::read_mesh(om, path, opt);
  } catch (const std::bad_alloc&) {
    throw InputError(path, "out of memory while reading the file (are its counts plausible?)");
  }
  if (!ok) throw InputError(path, "cannot read the file as " + ext + " (malformed or unsupported)");
  if (announced.vertices >= 0 && static_cast<long long>(om.n_vertices()) > announced.vertices)
    throw InputError(path, "has non-manifold faces (an edge shared by more than two faces, or faces meeting only at "
                           "a vertex), which the PLY/OFF reader can only load by adding " +
                               std::to_string(om.n_vertices() - announced.vertices) +
                               " vertices to the file's " + std::to_string(announced.vertices) +
                               ": save the mesh as OBJ, whose reader keeps the vertices as they are");
  if (announced.faces >= 0 && static_cast<long long>(om.n_faces()) < announced.faces)
    throw InputError(path, "only " + std::to_string(om.n_faces()) + " of its " + std::to_string(announced.faces) +
                               " faces could be read (a face with a vertex index out of range or repeated, or the "
                               "file ends early)");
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
