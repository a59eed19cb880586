// OBJ reading and writing. Vertex indices are the file's `v` lines, in order:
// a loader that makes one vertex per (v, vt) pair would change the vertex
// count of models with UV seams, and every correspondence with it.
#include "facetransfer/error.h"
#include "facetransfer/io.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string_view>

namespace ft {
namespace {

std::string slurp(const std::string& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw InputError(path, std::filesystem::exists(path, ec) ? "not a regular file" : "file not found");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open the file");
  std::string s;
  in.seekg(0, std::ios::end);
  s.resize(static_cast<size_t>(in.tellg()));
  in.seekg(0);
  in.read(s.data(), static_cast<std::streamsize>(s.size()));
  if (!in) throw InputError(path, "read failed");
  return s;
}

// A cursor over one line of text.
struct Cursor {
  const char* p;
  const char* end;
  void skipSpace() {
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  }
  bool atEnd() {
    skipSpace();
    return p >= end;
  }
  bool number(double& out) {
    skipSpace();
    if (p < end && *p == '+') ++p;  // from_chars does not take a leading '+'
    auto r = std::from_chars(p, end, out);
    if (r.ec == std::errc::result_out_of_range) {
      // 1e999 is a number, just not a double: take strtod's inf (or 0 for
      // 1e-999), so the caller reports it as infinite rather than missing.
      out = std::strtod(std::string(p, r.ptr).c_str(), nullptr);
      p = r.ptr;
      return true;
    }
    if (r.ec != std::errc()) return false;
    p = r.ptr;
    return true;
  }
  bool integer(long& out) {
    auto r = std::from_chars(p, end, out);
    if (r.ec != std::errc()) return false;
    p = r.ptr;
    return true;
  }
};

[[noreturn]] void fail(const std::string& path, size_t line, const std::string& what) {
  throw InputError(path, "line " + std::to_string(line) + ": " + what);
}

// Resolves a 1-based or negative (relative) OBJ index; -2 when malformed.
long resolve(long idx, size_t count) {
  if (idx > 0) return idx - 1;
  if (idx < 0) return static_cast<long>(count) + idx;
  return -2;
}

template <class LineFn>
void forEachLine(const std::string& text, LineFn&& fn) {
  const char* p = text.data();
  const char* end = p + text.size();
  size_t lineNo = 0;
  while (p < end) {
    const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<size_t>(end - p)));
    const char* le = nl ? nl : end;
    ++lineNo;
    fn(Cursor{p, le}, lineNo);
    p = nl ? nl + 1 : end;
  }
}

void checkFinite(const std::string& path, size_t line, const Vec3& v) {
  if (!std::isfinite(v.x()) || !std::isfinite(v.y()) || !std::isfinite(v.z()))
    fail(path, line, "vertex coordinate is NaN or infinite");
}

}  // namespace

Points readObjPositions(const std::string& path) { return parseObjPositions(slurp(path), path); }

Mesh readObj(const std::string& path) { return parseObj(slurp(path), path); }

namespace {

// The line's keyword ("v", "vt", "f", ...): what runs up to the first blank.
// Both readers take it so, and must: fuzz_obj found a "v\r\r 0 1 0" line
// that one counted as a vertex and the other did not.
std::string_view keyword(Cursor& c) {
  c.skipSpace();
  const char* kw = c.p;
  while (c.p < c.end && *c.p != ' ' && *c.p != '\t' && *c.p != '\r') ++c.p;
  return {kw, static_cast<size_t>(c.p - kw)};
}

}  // namespace

Points parseObjPositions(const std::string& text, const std::string& path) {
  Points pts;
  pts.reserve(text.size() / 40);
  forEachLine(text, [&](Cursor c, size_t line) {
    if (keyword(c) != "v") return;
    Vec3 v;
    if (!c.number(v.x()) || !c.number(v.y()) || !c.number(v.z()))
      fail(path, line, "a 'v' line needs three numbers");
    checkFinite(path, line, v);
    pts.push_back(v);
  });
  if (pts.empty()) throw InputError(path, "no vertices ('v' lines) in the file");
  return pts;
}

Mesh parseObj(const std::string& text, const std::string& path) {
  Mesh m;
  m.name = path;
  m.positions.reserve(text.size() / 40);
  std::vector<int> fv, ft_, fn;
  std::vector<size_t> polyLine;  // the line of each polygon, for index errors
  forEachLine(text, [&](Cursor c, size_t line) {
    const std::string_view kw = keyword(c);
    if (kw.empty() || kw[0] == '#') return;
    auto is = [&](const char* k) { return kw == k; };
    if (is("v")) {
      Vec3 v;
      if (!c.number(v.x()) || !c.number(v.y()) || !c.number(v.z()))
        fail(path, line, "a 'v' line needs three numbers");
      checkFinite(path, line, v);
      m.positions.push_back(v);
    } else if (is("vt")) {
      Vec2 t(0, 0);
      if (!c.number(t.x())) fail(path, line, "a 'vt' line needs a number");
      double second;
      if (c.number(second)) t.y() = second;
      m.uvs.push_back(t);
    } else if (is("vn")) {
      Vec3 n;
      if (!c.number(n.x()) || !c.number(n.y()) || !c.number(n.z()))
        fail(path, line, "a 'vn' line needs three numbers");
      m.normals.push_back(n);
    } else if (is("f")) {
      fv.clear();
      ft_.clear();
      fn.clear();
      bool hasT = false, hasN = false;
      while (!c.atEnd()) {
        long vi = 0, ti = 0, ni = 0;
        if (!c.integer(vi)) fail(path, line, "malformed face corner");
        vi = resolve(vi, m.positions.size());
        if (vi < 0) fail(path, line, "face references vertex 0 or one before the first");
        ti = -1, ni = -1;
        if (c.p < c.end && *c.p == '/') {
          ++c.p;
          if (c.p < c.end && *c.p != '/') {
            long t;
            if (!c.integer(t)) fail(path, line, "malformed texture index");
            ti = resolve(t, m.uvs.size());
            if (ti < 0 || ti >= static_cast<long>(m.uvs.size()))
              fail(path, line, "face references texture coordinate " + std::to_string(t) + " of " +
                                   std::to_string(m.uvs.size()));
            hasT = true;
          }
          if (c.p < c.end && *c.p == '/') {
            ++c.p;
            long nn;
            if (!c.integer(nn)) fail(path, line, "malformed normal index");
            ni = resolve(nn, m.normals.size());
            if (ni < 0 || ni >= static_cast<long>(m.normals.size()))
              fail(path, line, "face references normal " + std::to_string(nn) + " of " +
                                   std::to_string(m.normals.size()));
            hasN = true;
          }
        }
        if (vi > INT32_MAX - 1) fail(path, line, "vertex index too large");
        fv.push_back(static_cast<int>(vi));
        ft_.push_back(static_cast<int>(ti));
        fn.push_back(static_cast<int>(ni));
      }
      if (fv.size() < 3) fail(path, line, "a face needs at least three corners");
      m.addPolygon(fv, hasT ? ft_ : std::vector<int>{}, hasN ? fn : std::vector<int>{});
      polyLine.push_back(line);
    }
    // o, g, s, usemtl, mtllib, l, p and others carry nothing the transfer uses.
  });
  if (m.positions.empty()) throw InputError(path, "no vertices ('v' lines) in the file");
  // Positive indices may point at vertices that come later in the file; check
  // them all once the file is read.
  for (size_t p = 0; p < m.polygonCount(); ++p)
    for (int k = m.polyStart[p]; k < m.polyStart[p + 1]; ++k)
      if (m.polyVerts[k] >= static_cast<int>(m.positions.size()))
        fail(path, polyLine[p], "face " + std::to_string(p + 1) + " references vertex " +
                                    std::to_string(m.polyVerts[k] + 1) + " of " +
                                    std::to_string(m.positions.size()));
  return m;
}

namespace {

void appendNumber(std::string& s, double x) {
  char buf[32];
  // Shortest text that reads back to the same double: exact round trips.
  auto r = std::to_chars(buf, buf + sizeof buf, x);
  s.append(buf, r.ptr);
}

// Normals for the new positions, one per `vn` index the file used: each takes
// the summed normals of the polygons whose corners reference it, so hard
// edges (split normals) stay hard and smooth ones stay smooth.
Points recomputeNormals(const Mesh& mesh, const Points& pos) {
  Points acc(mesh.normals.size(), Vec3::Zero());
  for (size_t p = 0; p < mesh.polygonCount(); ++p) {
    const int b = mesh.polyStart[p], e = mesh.polyStart[p + 1];
    Vec3 n = Vec3::Zero();  // Newell's method: robust for non-planar polygons
    for (int k = b; k < e; ++k) {
      const Vec3& a = pos[mesh.polyVerts[k]];
      const Vec3& c = pos[mesh.polyVerts[k + 1 < e ? k + 1 : b]];
      n += Vec3((a.y() - c.y()) * (a.z() + c.z()), (a.z() - c.z()) * (a.x() + c.x()),
                (a.x() - c.x()) * (a.y() + c.y()));
    }
    for (int k = b; k < e; ++k)
      if (mesh.polyNormal[k] >= 0) acc[mesh.polyNormal[k]] += n;
  }
  for (size_t i = 0; i < acc.size(); ++i) {
    const double len = acc[i].norm();
    acc[i] = len > 0 ? Vec3(acc[i] / len) : mesh.normals[i];
  }
  return acc;
}

}  // namespace

void writeObj(const std::string& path, const Mesh& mesh, const Points& positions,
              const std::string& header) {
  if (positions.size() != mesh.vertexCount())
    throw InputError(path, "internal: " + std::to_string(positions.size()) +
                               " positions for a mesh of " + std::to_string(mesh.vertexCount()));
  writeFileAtomic(path, [&](std::ostream& out) {
    std::string s;
    s.reserve(mesh.vertexCount() * 40 + mesh.polyVerts.size() * 12);
    if (!header.empty()) {
      std::istringstream hs(header);
      for (std::string l; std::getline(hs, l);) s += "# " + l + "\n";
    }
    for (const auto& v : positions) {
      s += "v ";
      appendNumber(s, v.x());
      s += ' ';
      appendNumber(s, v.y());
      s += ' ';
      appendNumber(s, v.z());
      s += '\n';
    }
    for (const auto& t : mesh.uvs) {
      s += "vt ";
      appendNumber(s, t.x());
      s += ' ';
      appendNumber(s, t.y());
      s += '\n';
    }
    if (mesh.hasNormals())
      for (const auto& n : recomputeNormals(mesh, positions)) {
        s += "vn ";
        appendNumber(s, n.x());
        s += ' ';
        appendNumber(s, n.y());
        s += ' ';
        appendNumber(s, n.z());
        s += '\n';
      }
    for (size_t p = 0; p < mesh.polygonCount(); ++p) {
      s += 'f';
      for (int k = mesh.polyStart[p]; k < mesh.polyStart[p + 1]; ++k) {
        s += ' ';
        s += std::to_string(mesh.polyVerts[k] + 1);
        const int t = mesh.hasUV() ? mesh.polyUV[k] : -1;
        const int n = mesh.hasNormals() ? mesh.polyNormal[k] : -1;
        if (t >= 0 || n >= 0) {
          s += '/';
          if (t >= 0) s += std::to_string(t + 1);
          if (n >= 0) {
            s += '/';
            s += std::to_string(n + 1);
          }
        }
      }
      s += '\n';
      if (s.size() > (1u << 24)) {  // stream in chunks: sequences can be large
        out.write(s.data(), static_cast<std::streamsize>(s.size()));
        s.clear();
      }
    }
    out.write(s.data(), static_cast<std::streamsize>(s.size()));
  });
}

}  // namespace ft
