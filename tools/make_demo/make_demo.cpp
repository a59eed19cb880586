// make_demo: writes the synthetic demo head with ground truth (data/demo), laid out like
// the ICT evaluation data so the default tests and the demo need nothing outside the repo.
//
//   make_demo --out DIR
//
// Output is byte-identical on every run: fixed seeds (splitmix64), fixed decimals, "\n".
// See data/demo/README.md for what is written.

#include "face_model.h"
#include "meshing.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace make_demo;

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kBaseSpacing = 0.3;
constexpr double kTargetSpacing = 0.28;
constexpr double kCoarseSpacing = 0.46;
constexpr std::uint64_t kTargetSeed = 20250101;
constexpr std::uint64_t kCoarseSeed = 20250202;

// === Text output

/// Fixed decimals; never "-0.000".
std::string num(double x, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, x);
  if (buf[0] == '-' && std::strspn(buf + 1, "0.") == std::strlen(buf + 1)) return buf + 1;
  return buf;
}

/// Shortest round-trip-ish form for metadata.
std::string gnum(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.12g", x);
  if (std::strcmp(buf, "-0") == 0) return "0";
  return buf;
}

void write_file(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream f(path, std::ios::binary);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + path.string());
}

std::string vec_json(const Vec3& v) {
  return "[" + gnum(v.x()) + ", " + gnum(v.y()) + ", " + gnum(v.z()) + "]";
}

/// A tiny ordered JSON object writer (2-space indent, like the ICT data's landmark files).
class JsonObject {
 public:
  JsonObject& raw(const std::string& key, const std::string& value) {
    items_.push_back({key, value});
    return *this;
  }
  JsonObject& str(const std::string& key, const std::string& value) {
    return raw(key, quote(value));
  }
  JsonObject& number(const std::string& key, double v) { return raw(key, gnum(v)); }
  JsonObject& integer(const std::string& key, long v) { return raw(key, std::to_string(v)); }
  JsonObject& object(const std::string& key, const JsonObject& o) { return raw(key, o.dump(0)); }
  static std::string quote(const std::string& s) {
    std::string out = "\"";
    for (char c : s) {
      if (c == '"' || c == '\\') out += '\\';
      out += c;
    }
    return out + "\"";
  }
  std::string dump(int indent) const {
    const std::string pad(indent + 2, ' ');
    std::string out = "{\n";
    for (std::size_t i = 0; i < items_.size(); ++i) {
      std::string value = items_[i].second;
      // re-indent nested multi-line values
      std::string shifted;
      for (char c : value) {
        shifted += c;
        if (c == '\n') shifted += std::string(indent + 2, ' ');
      }
      out += pad + quote(items_[i].first) + ": " + shifted;
      out += i + 1 < items_.size() ? ",\n" : "\n";
    }
    return out + std::string(indent, ' ') + "}";
  }

 private:
  std::vector<std::pair<std::string, std::string>> items_;
};

std::string json_list(const std::vector<std::string>& items) {
  std::string out = "[";
  for (std::size_t i = 0; i < items.size(); ++i) out += (i ? ", " : "") + items[i];
  return out + "]";
}

std::string json_block_list(const std::vector<std::string>& items) {
  std::string out = "[\n";
  for (std::size_t i = 0; i < items.size(); ++i) {
    std::string shifted = "  ";
    for (char c : items[i]) {
      shifted += c;
      if (c == '\n') shifted += "  ";
    }
    out += shifted + (i + 1 < items.size() ? ",\n" : "\n");
  }
  return out + "]";
}

struct ObjText {
  std::vector<std::string> header;
  const std::vector<Vec3>* positions = nullptr;
  int decimals = 5;
  std::string tail;  ///< vt and f lines, shared by all files of a mesh
};

std::string obj_text(const ObjText& o) {
  std::string out;
  for (const std::string& h : o.header) out += "# " + h + "\n";
  for (const Vec3& p : *o.positions)
    out += "v " + num(p.x(), o.decimals) + " " + num(p.y(), o.decimals) + " " +
           num(p.z(), o.decimals) + "\n";
  return out + o.tail;
}

// === Landmarks

struct Landmarks {
  std::vector<int> vertex;  // 14, in landmark_defs() order
  int forehead = -1, chin = -1;
  std::vector<double> distance;  // to the defining surface point (cm)
  double forehead_distance = 0.0;
};

int nearest(const DemoMesh& m, const std::vector<Vec3>& pos, const Vec3& target, int margin,
            double* dist) {
  int best = -1;
  double bd = 1e300;
  for (std::size_t i = 0; i < pos.size(); ++i) {
    if (margin >= 0 && m.margin[i] != margin) continue;
    const double d = (pos[i] - target).norm();
    if (d < bd) bd = d, best = int(i);
  }
  if (best < 0) throw std::runtime_error("no landmark candidate");
  *dist = bd;
  return best;
}

Landmarks pick_landmarks(const DemoMesh& m, const Identity& id, const std::vector<Vec3>& pos) {
  Landmarks L;
  for (const LandmarkDef& d : landmark_defs()) {
    double dist = 0.0;
    L.vertex.push_back(nearest(m, pos, surface(id, d.at), d.margin, &dist));
    L.distance.push_back(dist);
  }
  L.chin = L.vertex[13];  // the chin landmark itself, as in the ICT data
  L.forehead = nearest(m, pos, surface(id, forehead_scale_point()), -1, &L.forehead_distance);
  return L;
}

std::string landmarks_json(const Landmarks& L) {
  std::vector<std::string> entries;
  for (std::size_t i = 0; i < L.vertex.size(); ++i) {
    JsonObject e;
    e.integer("id", landmark_defs()[i].id)
        .str("name", landmark_defs()[i].name)
        .integer("vertex", L.vertex[i]);
    entries.push_back(e.dump(0));
  }
  JsonObject sp;
  sp.integer("forehead", L.forehead).integer("chin", L.chin);
  JsonObject o;
  o.str("format", "facetransfer-landmarks/1")
      .str("mesh", "neutral.obj")
      .object("scale_points", sp)
      .raw("landmarks", json_block_list(entries));
  return o.dump(0) + "\n";
}

// === Checks that need 3D positions

/// Every face must face the same way as the surface (no folds in 3D). Expressions may
/// squash a face to zero area (a closed eye corner), neutrals may not.
void check_normals(const DemoMesh& m, const Identity& id, const std::vector<Vec3>& pos,
                   const char* what, bool allow_degenerate = false) {
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const std::vector<int>& F = m.faces[f];
    Vec3 n = Vec3::Zero();
    for (std::size_t c = 0; c < F.size(); ++c)
      n += pos[F[c]].cross(pos[F[(c + 1) % F.size()]]);
    UV centre{0.0, 0.0};
    for (int v : F) centre.u += m.param[v].u / F.size(), centre.v += m.param[v].v / F.size();
    const double d = n.dot(surface_normal(id, centre));
    if (allow_degenerate ? d < -1e-12 : d <= 1e-12)
      throw std::runtime_error(std::string(what) + ": face " + std::to_string(f) +
                               " is flipped in 3D");
  }
}

/// Largest distance from an upper-lid vertex of eye `slit` (after the blink) to the lower
/// lid polyline: 0 means the eye closes exactly.
double blink_gap(const DemoMesh& m, const std::vector<Vec3>& blinked, int slit) {
  std::vector<std::pair<double, int>> lower;
  for (std::size_t i = 0; i < m.param.size(); ++i)
    if (m.margin[i] == 2 * slit) lower.push_back({m.param[i].u, int(i)});
  std::sort(lower.begin(), lower.end());
  double worst = 0.0;
  for (std::size_t i = 0; i < m.param.size(); ++i) {
    if (m.margin[i] != 2 * slit + 1) continue;
    const Vec3& p = blinked[i];
    double best = 1e300;
    for (std::size_t k = 0; k + 1 < lower.size(); ++k) {
      const Vec3& a = blinked[lower[k].second];
      const Vec3& b = blinked[lower[k + 1].second];
      const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
      best = std::min(best, (a + t * (b - a) - p).norm());
    }
    worst = std::max(worst, best);
  }
  return worst;
}

// === Cases

std::vector<std::string> expression_names() {
  std::vector<std::string> names;
  for (Expression e : all_expressions()) names.push_back(expression_name(e));
  return names;
}

const char* kAxes = "+x = subject's left, +y = up, +z = forward (out of the face)";

void print_landmarks(const char* what, const Landmarks& L, const std::vector<Vec3>& pos,
                     const char* units) {
  std::printf("%s landmarks (%s):\n", what, units);
  for (std::size_t i = 0; i < L.vertex.size(); ++i) {
    const Vec3& p = pos[L.vertex[i]];
    std::printf("  %2d %-20s v %5d  (%9.3f, %9.3f, %9.3f)\n", landmark_defs()[i].id,
                landmark_defs()[i].name, L.vertex[i], p.x(), p.y(), p.z());
  }
  const Vec3& f = pos[L.forehead];
  std::printf("  scale forehead          v %5d  (%9.3f, %9.3f, %9.3f)  chin v %d, distance %.3f\n",
              L.forehead, f.x(), f.y(), f.z(), L.chin, (f - pos[L.chin]).norm());
}

void write_base(const fs::path& out) {
  const Identity id = base_identity();
  DemoMesh m = make_quad_grid(kBaseSpacing);
  check_topology(m, "base");
  std::vector<Vec3> neutral;
  for (const UV& p : m.param) neutral.push_back(surface(id, p));
  check_normals(m, id, neutral, "base");

  // UVs: two charts split along the midline (a seam, as real heads have), so there are
  // more vt than v and a loader that splits vertices per (v, vt) changes the count.
  const double U = layout::kUMax;
  std::vector<int> vt_right(m.param.size(), -1), vt_left(m.param.size(), -1);
  std::string tail;
  int nvt = 0;
  for (std::size_t i = 0; i < m.param.size(); ++i) {
    const UV p = m.param[i];
    const double t = 0.02 + 0.96 * (p.v - layout::kVMin) / (layout::kVMax - layout::kVMin);
    if (p.u <= 0.0) {
      tail += "vt " + num(0.02 + 0.46 * (p.u + U) / U, 5) + " " + num(t, 5) + "\n";
      vt_right[i] = ++nvt;
    }
    if (p.u >= 0.0) {
      tail += "vt " + num(0.52 + 0.46 * p.u / U, 5) + " " + num(t, 5) + "\n";
      vt_left[i] = ++nvt;
    }
  }
  for (const std::vector<int>& f : m.faces) {
    double cu = 0.0;
    for (int v : f) cu += m.param[v].u;
    tail += "f";
    for (int v : f)
      tail += " " + std::to_string(v + 1) + "/" + std::to_string(cu < 0.0 ? vt_right[v] : vt_left[v]);
    tail += "\n";
  }

  const std::string units = "units cm; " + std::string(kAxes);
  ObjText obj{{"FaceTransfer synthetic demo head: base neutral (quads, UVs)",
               "generated by tools/make_demo; see data/demo/README.md", units},
              &neutral, 5, tail};
  write_file(out / "base/neutral.obj", obj_text(obj));
  for (Expression e : all_expressions()) {
    std::vector<Vec3> shape;
    for (const UV& p : m.param) shape.push_back(expressed(id, e, p));
    check_normals(m, id, shape, expression_name(e), true);
    ObjText so{{std::string("FaceTransfer synthetic demo head: base expression ") +
                    expression_name(e) + " (same v order, vt and f as neutral.obj)",
                "generated by tools/make_demo; see data/demo/README.md", units},
               &shape, 5, tail};
    write_file(out / "base/shapes" / (std::string(expression_name(e)) + ".obj"), obj_text(so));
    if (e == Expression::kEyeBlinkL || e == Expression::kEyeBlinkR) {
      const int slit = e == Expression::kEyeBlinkL ? kLeftEye : kRightEye;
      std::printf("base %s: largest upper-to-lower lid gap %.2e cm\n", expression_name(e),
                  blink_gap(m, shape, slit));
    }
  }
  const Landmarks L = pick_landmarks(m, id, neutral);
  write_file(out / "base/landmarks.json", landmarks_json(L));

  std::printf("base: %zu vertices, %d vt, %zu quads\n", m.param.size(), nvt, m.faces.size());
  print_landmarks("base", L, neutral, "cm");
}

struct CaseSpec {
  std::string dir;
  Identity id;
  double spacing;
  std::uint64_t seed;
  double scale;      // 10 = millimetres
  double yaw_deg;    // about y
  double pitch_deg;  // about x
  Vec3 translation;  // in the case's units
  std::string units;
};

Eigen::Matrix3d rotation(double yaw_deg, double pitch_deg) {
  const double y = yaw_deg * kPi / 180.0, p = pitch_deg * kPi / 180.0;
  Eigen::Matrix3d ry, rx;
  ry << std::cos(y), 0, std::sin(y), 0, 1, 0, -std::sin(y), 0, std::cos(y);
  rx << 1, 0, 0, 0, std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p);
  return ry * rx;
}

std::string matrix_json(const Eigen::MatrixXd& M) {
  std::vector<std::string> rows;
  for (int r = 0; r < M.rows(); ++r) {
    std::vector<std::string> c;
    for (int k = 0; k < M.cols(); ++k) c.push_back(gnum(M(r, k)));
    rows.push_back(json_list(c));
  }
  return json_block_list(rows);
}

std::string identity_json(const Identity& id) {
  JsonObject o;
  o.str("name", id.name)
      .number("width_cm", id.width)
      .number("height_cm_per_unit", id.height)
      .number("depth_cm", id.depth)
      .number("y_offset_cm", id.y_offset)
      .number("jaw_narrow", id.jaw_narrow)
      .number("nose", id.nose)
      .number("nose_width", id.nose_width)
      .number("brow", id.brow)
      .number("cheek", id.cheek)
      .number("chin", id.chin)
      .number("lips", id.lips)
      .number("socket", id.socket);
  return o.dump(0);
}

void write_case(const fs::path& out, const CaseSpec& c) {
  DemoMesh m = make_tri_lattice(c.spacing, c.seed);
  check_topology(m, c.dir.c_str());
  // Landmarks and checks on the lattice order, then shuffle everything.
  {
    std::vector<Vec3> pos;
    for (const UV& p : m.param) pos.push_back(surface(c.id, p));
    check_normals(m, c.id, pos, c.dir.c_str());
  }
  SplitMix64 rng(c.seed ^ 0x5eed5eed5eedull);
  shuffle(m, rng);
  check_topology(m, c.dir.c_str());

  const std::size_t nv = m.param.size();
  std::vector<Vec3> base_frame;
  for (const UV& p : m.param) base_frame.push_back(surface(c.id, p));
  const Landmarks L = pick_landmarks(m, c.id, base_frame);

  std::vector<int> mask(nv);
  Vec3 lo = Vec3::Constant(1e300), hi = Vec3::Constant(-1e300);
  int mask_count = 0;
  for (std::size_t i = 0; i < nv; ++i) {
    mask[i] = in_face_mask(m.param[i]) ? 1 : 0;
    if (mask[i]) {
      ++mask_count;
      lo = lo.cwiseMin(base_frame[i]);
      hi = hi.cwiseMax(base_frame[i]);
    }
  }
  const Vec3 centre = 0.5 * (lo + hi);
  const Eigen::Matrix3d R = rotation(c.yaw_deg, c.pitch_deg);
  auto to_case = [&](const Vec3& x) -> Vec3 {
    return c.scale * (centre + R * (x - centre)) + c.translation;
  };
  std::vector<Vec3> neutral;
  for (const Vec3& x : base_frame) neutral.push_back(to_case(x));

  const int decimals = c.scale == 1.0 ? 5 : 4;
  std::string ftext;
  for (const std::vector<int>& f : m.faces) {
    ftext += "f";
    for (int v : f) ftext += " " + std::to_string(v + 1);
    ftext += "\n";
  }
  const std::string frame =
      c.scale == 1.0 ? "units cm, base frame: " + std::string(kAxes)
                     : "units " + c.units + ", moved by a similarity transform (see meta.json 'transform')";
  write_file(out / c.dir / "neutral.obj",
             obj_text({{"FaceTransfer synthetic demo head: case " + c.dir + ", neutral",
                        "generated by tools/make_demo; see data/demo/README.md", frame},
                       &neutral, decimals, ftext}));
  for (Expression e : all_expressions()) {
    std::vector<Vec3> truth_base, truth;
    for (const UV& p : m.param) truth_base.push_back(expressed(c.id, e, p));
    check_normals(m, c.id, truth_base, (c.dir + " " + expression_name(e)).c_str(), true);
    for (const Vec3& x : truth_base) truth.push_back(to_case(x));
    write_file(out / c.dir / "truth" / (std::string(expression_name(e)) + ".obj"),
               obj_text({{"FaceTransfer synthetic demo head: case " + c.dir +
                              ", ground truth " + expression_name(e) +
                              " (same v count/order and f as neutral.obj)",
                          "generated by tools/make_demo; see data/demo/README.md", frame},
                         &truth, decimals, ftext}));
    if (e == Expression::kEyeBlinkL || e == Expression::kEyeBlinkR) {
      const int slit = e == Expression::kEyeBlinkL ? kLeftEye : kRightEye;
      const int up = L.vertex[e == Expression::kEyeBlinkL ? 6 : 4];
      const int dn = L.vertex[e == Expression::kEyeBlinkL ? 7 : 5];
      std::printf("%s %s: lid landmarks %.3f -> %.2e %s apart, largest lid gap %.2e cm\n",
                  c.dir.c_str(), expression_name(e), (neutral[up] - neutral[dn]).norm(),
                  (truth[up] - truth[dn]).norm(), c.units.c_str(),
                  blink_gap(m, truth_base, slit));
    }
    if (e == Expression::kJawOpen)
      std::printf("%s jawOpen: lower lip moves %.3f %s\n", c.dir.c_str(),
                  (truth[L.vertex[12]] - neutral[L.vertex[12]]).norm(), c.units.c_str());
  }

  std::string mask_text;
  for (int v : mask) mask_text += v ? "1\n" : "0\n";
  write_file(out / c.dir / "face_mask.txt", mask_text);
  write_file(out / c.dir / "landmarks.json", landmarks_json(L));

  // meta.json
  Eigen::Matrix4d M = Eigen::Matrix4d::Identity();
  M.topLeftCorner<3, 3>() = c.scale * R;
  M.topRightCorner<3, 1>() = c.scale * (centre - R * centre) + c.translation;
  const Vec3 left = R * Vec3::UnitX(), up = R * Vec3::UnitY(), fwd = R * Vec3::UnitZ();
  std::vector<std::string> expr;
  for (const std::string& n : expression_names()) expr.push_back(JsonObject::quote(n));
  std::vector<std::string> ldist;
  for (double d : L.distance) ldist.push_back(num(d, 6));

  JsonObject sim;
  sim.number("uniform_scale", c.scale)
      .str("units", c.units)
      .number("yaw_deg_about_y", c.yaw_deg)
      .number("pitch_deg_about_x", c.pitch_deg)
      .number("roll_deg_about_z", 0.0)
      .str("rotation_convention",
           "R = Ry(yaw) @ Rx(pitch), right-handed, column vectors, positive = counter-clockwise "
           "looking down the axis towards the origin")
      .raw("rotation_matrix", matrix_json(R))
      .raw("translation", vec_json(c.translation))
      .str("translation_units", c.units)
      .raw("face_centre_in_target", vec_json(c.scale * centre + c.translation));
  JsonObject transform;
  transform
      .str("type", c.scale == 1.0 && c.yaw_deg == 0.0 && c.pitch_deg == 0.0
                       ? "identity: the case is in the base frame and units"
                       : "similarity transform about the face centre, applied to neutral AND "
                         "truth; landmarks and face mask are vertex indices and do not change")
      .str("formula", "x_target = s * (centre + R @ (x_base - centre)) + t")
      .raw("centre", vec_json(centre))
      .str("centre_definition", "bbox centre of the face-mask vertices of this identity, base frame")
      .str("centre_units", "cm (base frame)")
      .object("similarity", sim)
      .raw("matrix_4x4_similarity", matrix_json(M))
      .str("matrix_4x4_similarity_note", "x_target = M @ [x_base, 1], x_base in cm");
  JsonObject mesh;
  mesh.str("kind",
           "row-offset triangular lattice on the parameter domain, jittered, rows warped to "
           "conform to the eye and mouth holes, rows zipped by the shorter diagonal")
      .number("lattice_spacing_param", c.spacing)
      .integer("vertices", long(nv))
      .integer("polygons", long(m.faces.size()))
      .raw("polygon_sizes", "{\"3\": " + std::to_string(m.faces.size()) + "}")
      .integer("boundary_loops", 4)
      .str("vertex_order", "randomly permuted (splitmix64 Fisher-Yates), polygon order too, and "
                           "each triangle's first corner rotated");
  JsonObject lm;
  lm.str("rule", "nearest vertex to the landmark's parameter point on this identity's "
                 "surface; eyelids only among the vertices of that lid's hole boundary")
      .raw("distances_cm", json_list(ldist))
      .number("forehead_distance_cm", std::stod(num(L.forehead_distance, 6)));
  JsonObject meta;
  meta.str("case", c.dir)
      .str("generator", "tools/make_demo (FaceTransfer), deterministic")
      .integer("seed", long(c.seed))
      .str("units", c.units)
      .str("axes", c.scale == 1.0 && c.yaw_deg == 0.0 && c.pitch_deg == 0.0
                       ? std::string(kAxes)
                       : "the base frame rotated by R: in target coordinates subject's left = " +
                             vec_json(left) + ", up = " + vec_json(up) +
                             ", forward (out of the face) = " + vec_json(fwd))
      .raw("identity", identity_json(c.id))
      .object("mesh", mesh)
      .object("transform", transform)
      .str("truth_construction",
           "each target vertex is a material point (u, v) of the parameter domain; truth = "
           "the expression evaluated for this identity at that point, then the transform")
      .object("landmark_mapping", lm)
      .str("face_mask_file", "face_mask.txt")
      .integer("face_mask_vertices", mask_count)
      .str("face_mask_definition",
           "1 = the vertex's parameter point is inside the face ellipse (u/7.4)^2 + "
           "((v+0.15)/8.6)^2 <= 1 (front face, without the outer rim)")
      .raw("expressions", json_list(expr))
      .integer("obj_decimals", decimals);
  write_file(out / c.dir / "meta.json", meta.dump(0) + "\n");

  std::printf("%s: %zu vertices, %zu triangles, %d face-mask vertices (%s)\n", c.dir.c_str(), nv,
              m.faces.size(), mask_count, c.units.c_str());
  print_landmarks(c.dir.c_str(), L, neutral, c.units.c_str());
}

int usage(const char* argv0, int code) {
  (code ? std::cerr : std::cout) << "usage: " << argv0 << " --out DIR\n"
                                 << "Writes the synthetic demo head (base, target, target_coarse) "
                                    "with ground truth into DIR.\n";
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (a == "-h" || a == "--help") {
      return usage(argv[0], 0);
    } else {
      return usage(argv[0], 2);
    }
  }
  if (out.empty()) return usage(argv[0], 2);
  try {
    write_base(out);
    write_case(out, {"target", target_identity(), kTargetSpacing, kTargetSeed, 10.0, 20.0, 10.0,
                     Vec3(35.0, -110.0, 20.0), "mm"});
    write_case(out, {"target_coarse", coarse_identity(), kCoarseSpacing, kCoarseSeed, 1.0, 0.0,
                     0.0, Vec3::Zero(), "cm"});
  } catch (const std::exception& e) {
    std::cerr << "make_demo: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
