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
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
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

struct PlyProperty {
  bool list = false;
  std::string countType, type, name;
};

struct PlyElement {
  std::string name;
  long long count = 0, minBytes = 0;
  std::vector<PlyProperty> props;
};

// OpenMesh 9's ASCII PLY reader never checks its stream: a token its
// extraction cannot take (a negative index for an unsigned list, a word for a
// number) makes it loop forever (fuzz_openmesh). So every token of the body
// is checked against its property first, and face indices against the
// vertex count.
void checkPlyAsciiBody(const std::string& path, size_t bodyStart, const std::vector<PlyElement>& elements,
                       long long vertices) {
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(bodyStart));
  std::string body((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  size_t p = 0;
  std::string where;
  auto next = [&]() -> std::string {
    while (p < body.size() && std::isspace(static_cast<unsigned char>(body[p]))) ++p;
    if (p >= body.size()) headerFail(path, "the file ends inside " + where);
    const size_t b = p;
    while (p < body.size() && !std::isspace(static_cast<unsigned char>(body[p]))) ++p;
    return body.substr(b, p - b);
  };
  auto isFloat = [](const std::string& t) { return t == "float" || t == "float32" || t == "double" || t == "float64"; };
  // The value of an integer token, or fail; floats only need to be finite numbers.
  auto value = [&](const std::string& tok, const std::string& type) -> long long {
    const char* b = tok.c_str();
    char* e = nullptr;
    if (isFloat(type)) {
      const double d = std::strtod(b, &e);
      if (*e != '\0' || tok.find_first_not_of("0123456789+-.eE") != std::string::npos || !std::isfinite(d))
        headerFail(path, where + ": '" + tok.substr(0, 20) + "' is not a finite number");
      return 0;
    }
    errno = 0;
    const long long v = std::strtoll(b, &e, 10);
    const bool isUnsigned = type[0] == 'u';
    const int bits = type.find('8') != std::string::npos || type == "char" || type == "uchar" ? 8
                     : type.find("16") != std::string::npos || type == "short" || type == "ushort" ? 16 : 32;
    const long long lo = isUnsigned ? 0 : -(1ll << (bits - 1)), hi = isUnsigned ? (1ll << bits) - 1 : (1ll << (bits - 1)) - 1;
    if (*e != '\0' || errno == ERANGE || tok.find_first_not_of("0123456789+-") != std::string::npos || v < lo || v > hi)
      headerFail(path, where + ": '" + tok.substr(0, 20) + "' is not a " + type);
    return v;
  };
  for (const auto& el : elements)
    for (long long i = 0; i < el.count; ++i)
      for (const auto& pr : el.props) {
        where = "PLY element '" + el.name + "' " + std::to_string(i) + ", property '" + pr.name + "'";
        if (!pr.list) {
          value(next(), pr.type);
          continue;
        }
        const long long n = value(next(), pr.countType);
        if (n < 0) headerFail(path, where + ": negative list length");
        const bool indices = el.name == "face" && (pr.name == "vertex_indices" || pr.name == "vertex_index");
        for (long long k = 0; k < n; ++k) {
          const long long v = value(next(), pr.type);
          if (indices && !isFloat(pr.type) && (v < 0 || v >= vertices))
            headerFail(path, where + ": vertex index " + std::to_string(v) + " is out of range (" +
                                 std::to_string(vertices) + " vertices)");
        }
      }
}

// OpenMesh 9's PLY header parser crashes (SEGV) on a property line before
// any element, and loops forever on other malformed headers ("end_header"
// inside a line, a property without a name, a version other than 1.0, bytes
// outside ASCII), all found by fuzz_openmesh: so a header passes only if
// every line is well formed.
Announced checkPlyHeader(const std::string& path, long long fileSize) {
  const std::string head = readHead(path, 1 << 16);
  bool ascii = true, ended = false, sawFormat = false;
  std::vector<PlyElement> elements;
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
    // Comments too: OpenMesh's format probe (can_u_read) crashes on some
    // comment and obj_info lines of binary bytes (fuzz_openmesh).
    if (!printable) headerFail(path, at + "not a PLY header line: it holds binary bytes");
    if (lineNo == 1) {
      if (key != "ply" || t.size() != 1) headerFail(path, at + "a PLY file starts with a line 'ply'");
    } else if (key == "end_header" && t.size() == 1) {
      ended = true;
    } else if (key == "format" && t.size() == 3) {
      // Once, before the elements: with two, this check and OpenMesh could
      // each take a different one (fuzz_openmesh: an ASCII body read as
      // binary here, and OpenMesh reserving gigabytes).
      if (sawFormat) headerFail(path, at + "a second 'format' line");
      if (!elements.empty()) headerFail(path, at + "the 'format' line comes after an element");
      sawFormat = true;
      if (t[1] != "ascii" && t[1] != "binary_little_endian" && t[1] != "binary_big_endian")
        headerFail(path, at + "unknown format '" + t[1] + "'");
      if (t[2] != "1.0") headerFail(path, at + "PLY version '" + t[2] + "' (only 1.0 exists)");
      ascii = t[1] == "ascii";
    } else if (key == "comment" || key == "obj_info") {
    } else if (key == "element" && t.size() == 3) {
      for (const auto& e : elements)
        if (e.name == t[1]) headerFail(path, at + "a second element '" + t[1] + "'");
      elements.push_back({t[1], parseCount(t[2], path, "PLY element '" + t[1] + "'"), 0, {}});
    } else if (key == "property" && elements.empty()) {
      headerFail(path, at + "a property before any element");
    } else if (key == "property" && t.size() == 3 && t[1] != "list") {
      const long long size = scalarSize(t[1]);
      elements.back().minBytes += ascii ? 2 : size;
      elements.back().props.push_back({false, "", t[1], t[2]});
    } else if (key == "property" && t.size() == 5 && t[1] == "list") {
      const long long countSize = scalarSize(t[2]);
      scalarSize(t[3]);
      elements.back().minBytes += ascii ? 2 : countSize;
      elements.back().props.push_back({true, t[2], t[3], t[4]});
    } else {
      headerFail(path, at + "not a PLY header line: '" + (key.empty() ? std::string("(empty)") : key) +
                           (t.size() > 1 ? " ..." : "") + "'");
    }
  }
  if (!sawFormat) headerFail(path, "PLY header has no 'format' line");
  Announced a;
  long long left = fileSize - static_cast<long long>(pos);
  for (const auto& e : elements) {
    // With no properties an element takes no bytes, so its count bounds
    // nothing, and OpenMesh reserves it whole (fuzz_openmesh: 'element face
    // 2000000000' whose only line after it was an obj_info, 8 GB).
    if (e.count > 0 && e.props.empty())
      headerFail(path, "PLY element '" + e.name + "': " + std::to_string(e.count) + " announced, but it has no properties");
    checkFits(path, "PLY element '" + e.name + "'", e.count, e.minBytes, left);
    left -= e.count * e.minBytes;
    if (e.name == "vertex") a.vertices = e.count;
    if (e.name == "face") a.faces = e.count;
  }
  if (ascii) checkPlyAsciiBody(path, pos, elements, a.vertices);
  return a;
}

// The OFF body line by line, for the same reason as checkPlyAsciiBody: a
// vertex line holds 3 to 12 finite numbers within float range, a face line
// "n i1 .. in [colour]" with n >= 3, indices in range and at most 4 colour
// values. OpenMesh does not read line by line, so anything it could read
// differently from this is refused: blank lines, '#' comments, a face of
// fewer than 3 corners (fuzz_openmesh found it taking a colour for a corner
// count and reserving gigabytes).
void checkOffAsciiBody(const std::string& path, size_t bodyStart, const Announced& a) {
  // Blank as the stream's >> sees it: a form feed alone is a blank line too
  // (fuzz_openmesh: "\f" passed as a face line and held no corner count).
  auto blank = [](const std::string& l) {
    return std::all_of(l.begin(), l.end(), [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; });
  };
  std::ifstream in(path, std::ios::binary);
  in.seekg(static_cast<std::streamoff>(bodyStart));
  std::string line;
  long long lineNo = 0;
  // The rest of the counts line.
  if (std::getline(in, line) && !blank(line))
    headerFail(path, "OFF header: the counts line holds more than three counts");
  auto nextLine = [&](const std::string& what) {
    for (;;) {
      if (!std::getline(in, line)) headerFail(path, "the file ends before " + what);
      ++lineNo;
      if (line.find('#') != std::string::npos)
        headerFail(path, what + ": '#' comments are not supported by the OFF reader");
      if (blank(line)) headerFail(path, what + ": blank lines inside the OFF data are not supported");
      return;
    }
  };
  auto number = [&](const std::string& tok, const std::string& what) {
    char* e = nullptr;
    const double d = std::strtod(tok.c_str(), &e);
    if (*e != '\0' || tok.find_first_not_of("0123456789+-.eE") != std::string::npos || !(std::abs(d) < 3e38))
      headerFail(path, what + ": '" + tok.substr(0, 20) + "' is not a finite number in float range");
    return d;
  };
  for (long long v = 0; v < a.vertices; ++v) {
    const std::string what = "OFF vertex " + std::to_string(v);
    nextLine(what);
    std::istringstream w(line);
    int n = 0;
    for (std::string tok; w >> tok; ++n) number(tok, what);
    if (n < 3 || n > 12) headerFail(path, what + ": " + std::to_string(n) + " numbers (3 coordinates, then at most 9 more)");
  }
  for (long long f = 0; f < a.faces; ++f) {
    const std::string what = "OFF face " + std::to_string(f);
    nextLine(what);
    std::istringstream w(line);
    std::vector<std::string> t;
    for (std::string tok; w >> tok;) t.push_back(tok);
    const double n = number(t[0], what);
    if (n < 3 || n != std::floor(n) || n + 1 > static_cast<double>(t.size()) || t.size() > n + 5)
      headerFail(path, what + ": '" + t[0] + "' corners (3 or more), then " + std::to_string(t.size() - 1) +
                           " numbers (the corners and at most 4 colour values)");
    for (size_t k = 1; k <= static_cast<size_t>(n); ++k) {
      const double idx = number(t[k], what);
      if (idx < 0 || idx >= static_cast<double>(a.vertices) || idx != std::floor(idx))
        headerFail(path, what + ": vertex index " + t[k].substr(0, 20) + " is out of range (" +
                             std::to_string(a.vertices) + " vertices)");
    }
    for (size_t k = static_cast<size_t>(n) + 1; k < t.size(); ++k) number(t[k], what);  // a colour
  }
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
  checkOffAsciiBody(path, p, a);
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
