#include "meshing.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

namespace make_demo {
namespace {

double smoothstep(double x) {
  x = std::min(1.0, std::max(0.0, x));
  return x * x * (3.0 - 2.0 * x);
}
double bump(double r) { return r < 1.0 ? (1.0 - r * r) * (1.0 - r * r) : 0.0; }

// The holes sit in "bands": one row interval of the mesh whose two rows are pulled apart
// (eyes) or together (mouth) around the hole, and stay ordinary rows beyond its corners.
enum Band { kEyeBand = 0, kMouthBand = 1 };
struct BandDef {
  double vc;
  std::vector<int> slit_ids;  // sorted by u
};
const std::array<BandDef, 2>& bands() {
  static const std::array<BandDef, 2> b = {{
      {layout::kEyeV, {kRightEye, kLeftEye}},
      {layout::kMouthV, {kMouth}},
  }};
  return b;
}

struct RowTag {
  int band = -1;       // -1: ordinary row
  bool upper = false;  // upper (true) or lower row of the band
};

/// Half-height of a band row's offset from the centre line at u: the hole's own boundary
/// inside its span, back to half the row spacing `hb` within ext_radius of its corners.
double band_offset(const Slit& s, bool upper, double u, double hb) {
  if (s.in_span(u)) return upper ? s.upper(u) : s.lower(u);
  const double d = u < s.u0() ? s.u0() - u : u - s.u1();
  if (d >= s.ext_radius) return hb;
  return s.corner + (hb - s.corner) * smoothstep(d / s.ext_radius);
}

double band_row_offset(int band, bool upper, double u, double hb) {
  double h = hb;
  for (int k : bands()[band].slit_ids) {
    const double hk = band_offset(slits()[k], upper, u, hb);
    if (hk != hb) h = hk;  // the slits of a band are far enough apart not to overlap
  }
  return h;
}

/// The warp from grid row coordinate t to parameter v at u. Band rows lie exactly on the
/// hole boundaries; the rows beside them follow with a falloff that keeps v increasing in t
/// (the largest slope term is 0.4 * 1.54 / 1.6 < 1).
double row_warp(double u, double t, RowTag tag, double hb) {
  if (tag.band >= 0) {
    const double vc = bands()[tag.band].vc;
    const double h = band_row_offset(tag.band, tag.upper, u, hb);
    return tag.upper ? vc + h : vc - h;
  }
  double v = t;
  for (int b = 0; b < 2; ++b) {
    const double vc = bands()[b].vc;
    for (int k : bands()[b].slit_ids) {
      const Slit& s = slits()[k];
      if (t >= vc + hb) {
        const double x = (t - vc - hb) / s.grid_radius;
        v += (band_offset(s, true, u, hb) - hb) * bump(x);
      } else if (t <= vc - hb) {
        const double x = (vc - hb - t) / s.grid_radius;
        v -= (band_offset(s, false, u, hb) - hb) * bump(x);
      }
    }
  }
  return v;
}

/// Nodes from lo to hi through every knot, uniform between knots at about `spacing`.
std::vector<double> nodes(double lo, double hi, std::vector<double> knots, double spacing) {
  knots.push_back(lo);
  knots.push_back(hi);
  std::sort(knots.begin(), knots.end());
  knots.erase(std::unique(knots.begin(), knots.end()), knots.end());
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < knots.size(); ++i) {
    const double a = knots[i], b = knots[i + 1];
    const long n = std::max(1L, std::lround((b - a) / spacing));
    for (long k = 0; k < n; ++k) out.push_back(k == 0 ? a : a + (b - a) * double(k) / double(n));
  }
  out.push_back(knots.back());
  return out;
}

struct Rows {
  std::vector<double> t;
  std::vector<RowTag> tag;
};

Rows make_rows(double spacing) {
  const double hb = 0.5 * spacing;
  std::vector<double> knots;
  for (const BandDef& b : bands()) {
    knots.push_back(b.vc - hb);
    knots.push_back(b.vc + hb);
  }
  Rows r;
  r.t = nodes(layout::kVMin, layout::kVMax, knots, spacing);
  r.tag.resize(r.t.size());
  for (std::size_t j = 0; j < r.t.size(); ++j)
    for (int b = 0; b < 2; ++b) {
      if (r.t[j] == bands()[b].vc - hb) r.tag[j] = {b, false};
      if (r.t[j] == bands()[b].vc + hb) r.tag[j] = {b, true};
    }
  for (int b = 0; b < 2; ++b) {
    int found = 0;
    for (std::size_t j = 0; j + 1 < r.t.size(); ++j)
      if (r.tag[j].band == b && !r.tag[j].upper && r.tag[j + 1].band == b && r.tag[j + 1].upper)
        ++found;
    if (found != 1) throw std::runtime_error("make_rows: band rows are not adjacent");
  }
  return r;
}

int margin_of(RowTag tag, double u) {
  if (tag.band < 0) return -1;
  for (int k : bands()[tag.band].slit_ids)
    if (slits()[k].in_span(u)) return 2 * k + (tag.upper ? 1 : 0);
  return -1;
}

/// Column knots: every hole corner and centre (and the midline), so that both rows of a
/// band have vertices exactly there.
std::vector<double> band_knots(int band) {
  std::vector<double> k;
  for (int s : bands()[band].slit_ids) {
    k.push_back(slits()[s].u0());
    k.push_back(slits()[s].uc);
    k.push_back(slits()[s].u1());
  }
  return k;
}

double orient(UV a, UV b, UV c) {
  return (b.u - a.u) * (c.v - a.v) - (b.v - a.v) * (c.u - a.u);
}

}  // namespace

DemoMesh make_quad_grid(double spacing) {
  const double hb = 0.5 * spacing;
  std::vector<double> knots = {0.0};
  for (int b = 0; b < 2; ++b)
    for (double k : band_knots(b)) knots.push_back(k);
  const std::vector<double> cols = nodes(-layout::kUMax, layout::kUMax, knots, spacing);
  const Rows rows = make_rows(spacing);
  const int nc = int(cols.size()), nr = int(rows.t.size());

  DemoMesh m;
  for (int j = 0; j < nr; ++j)
    for (int i = 0; i < nc; ++i) {
      m.param.push_back({cols[i], row_warp(cols[i], rows.t[j], rows.tag[j], hb)});
      m.margin.push_back(margin_of(rows.tag[j], cols[i]));
    }
  for (int j = 0; j + 1 < nr; ++j) {
    const bool band_pair = rows.tag[j].band >= 0 && !rows.tag[j].upper &&
                           rows.tag[j + 1].band == rows.tag[j].band && rows.tag[j + 1].upper;
    for (int i = 0; i + 1 < nc; ++i) {
      if (band_pair) {
        bool hole = false;
        for (int k : bands()[rows.tag[j].band].slit_ids)
          hole = hole || (slits()[k].in_span(cols[i]) && slits()[k].in_span(cols[i + 1]));
        if (hole) continue;
      }
      const int a = j * nc + i;
      m.faces.push_back({a, a + 1, a + nc + 1, a + nc});
    }
  }
  return m;
}

DemoMesh make_tri_lattice(double spacing, std::uint64_t seed) {
  SplitMix64 rng(seed);
  const double hb = 0.5 * spacing;
  const double U = layout::kUMax;
  const Rows rows = make_rows(spacing);
  const long n = std::lround(2.0 * U / spacing);
  const double du = 2.0 * U / double(n);

  DemoMesh m;
  std::vector<std::vector<int>> row_vertices(rows.t.size());
  for (std::size_t j = 0; j < rows.t.size(); ++j) {
    const RowTag tag = rows.tag[j];
    // Row-offset lattice with jitter; the border columns stay at +-U.
    std::vector<double> us;
    const double off = (j % 2) ? 0.5 * du : 0.0;
    for (long i = 0;; ++i) {
      const double x = -U + off + double(i) * du;
      if (x > U - 0.35 * du) break;
      if (x < -U + 0.35 * du) continue;
      us.push_back(x + du * 0.15 * (2.0 * rng.uniform() - 1.0));
    }
    if (tag.band >= 0) {
      // Put vertices exactly on the hole corners and centres; drop lattice points too close.
      const std::vector<double> req = band_knots(tag.band);
      std::vector<double> kept;
      for (double x : us) {
        bool close = false;
        for (double r : req) close = close || std::fabs(x - r) < 0.4 * du;
        if (!close) kept.push_back(x);
      }
      for (double r : req) kept.push_back(r);
      us = kept;
    }
    us.push_back(-U);
    us.push_back(U);
    std::sort(us.begin(), us.end());
    const bool edge_row = j == 0 || j + 1 == rows.t.size();
    for (double u : us) {
      double t = rows.t[j];
      if (tag.band < 0 && !edge_row) t += 0.1 * spacing * (2.0 * rng.uniform() - 1.0);
      row_vertices[j].push_back(int(m.param.size()));
      m.param.push_back({u, row_warp(u, t, tag, hb)});
      m.margin.push_back(margin_of(tag, u));
    }
  }

  // Zip two rows together between aligned ends, preferring the shorter diagonal.
  auto zip = [&](const std::vector<int>& A, std::size_t a0, std::size_t a1,
                 const std::vector<int>& B, std::size_t b0, std::size_t b1) {
    std::size_t i = a0, k = b0;
    while (i < a1 || k < b1) {
      bool adv_a;
      if (i == a1) {
        adv_a = false;
      } else if (k == b1) {
        adv_a = true;
      } else {
        const UV pa = m.param[A[i]], pa1 = m.param[A[i + 1]];
        const UV pb = m.param[B[k]], pb1 = m.param[B[k + 1]];
        const bool ok_a = orient(pa, pa1, pb) > 0.0, ok_b = orient(pa, pb1, pb) > 0.0;
        const double da = std::hypot(pa1.u - pb.u, pa1.v - pb.v);
        const double db = std::hypot(pb1.u - pa.u, pb1.v - pa.v);
        adv_a = ok_a && (!ok_b || da <= db);
      }
      if (adv_a) {
        m.faces.push_back({A[i], A[i + 1], B[k]});
        ++i;
      } else {
        m.faces.push_back({A[i], B[k + 1], B[k]});
        ++k;
      }
    }
  };
  auto index_of = [&](const std::vector<int>& row, double u) {
    for (std::size_t i = 0; i < row.size(); ++i)
      if (m.param[row[i]].u == u) return i;
    throw std::runtime_error("make_tri_lattice: corner vertex missing");
  };

  for (std::size_t j = 0; j + 1 < rows.t.size(); ++j) {
    const std::vector<int>& A = row_vertices[j];
    const std::vector<int>& B = row_vertices[j + 1];
    const bool band_pair = rows.tag[j].band >= 0 && !rows.tag[j].upper &&
                           rows.tag[j + 1].band == rows.tag[j].band && rows.tag[j + 1].upper;
    if (!band_pair) {
      zip(A, 0, A.size() - 1, B, 0, B.size() - 1);
      continue;
    }
    std::size_t a = 0, b = 0;
    for (int k : bands()[rows.tag[j].band].slit_ids) {
      const Slit& s = slits()[k];
      zip(A, a, index_of(A, s.u0()), B, b, index_of(B, s.u0()));
      a = index_of(A, s.u1());
      b = index_of(B, s.u1());
    }
    zip(A, a, A.size() - 1, B, b, B.size() - 1);
  }
  return m;
}

void check_topology(const DemoMesh& m, const char* what) {
  auto fail = [&](const std::string& msg) {
    throw std::runtime_error(std::string(what) + ": " + msg);
  };
  const int nv = int(m.param.size());
  std::vector<int> used(nv, 0);
  std::map<std::pair<int, int>, int> directed;
  for (std::size_t f = 0; f < m.faces.size(); ++f) {
    const std::vector<int>& F = m.faces[f];
    const int n = int(F.size());
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b)
        for (int c = b + 1; c < n; ++c)
          if (orient(m.param[F[a]], m.param[F[b]], m.param[F[c]]) <= 1e-9)
            fail("face " + std::to_string(f) + " is inverted or degenerate in parameter space");
    for (int a = 0; a < n; ++a) {
      used[F[a]] = 1;
      if (directed.count({F[a], F[(a + 1) % n]}))
        fail("edge used twice in the same direction");
      directed[{F[a], F[(a + 1) % n]}] = int(f);
    }
  }
  for (int v = 0; v < nv; ++v)
    if (!used[v]) fail("vertex " + std::to_string(v) + " is not used");

  // Components (union-find over edges), boundary loops and Euler characteristic.
  std::vector<int> parent(nv);
  std::iota(parent.begin(), parent.end(), 0);
  auto find = [&](int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  std::map<int, int> next_on_boundary;
  long edges = 0;
  for (const auto& [e, f] : directed) {
    parent[find(e.first)] = find(e.second);
    if (!directed.count({e.second, e.first})) {
      if (next_on_boundary.count(e.first)) fail("boundary is not manifold");
      next_on_boundary[e.first] = e.second;
      ++edges;
    } else if (e.first < e.second) {
      ++edges;
    }
  }
  int components = 0;
  for (int v = 0; v < nv; ++v) components += find(v) == v;
  if (components != 1) fail(std::to_string(components) + " connected components");
  int loops = 0;
  std::map<int, int> seen;
  for (const auto& [start, unused] : next_on_boundary) {
    if (seen.count(start)) continue;
    ++loops;
    int v = start;
    do {
      seen[v] = 1;
      v = next_on_boundary.at(v);
    } while (v != start);
  }
  if (loops != 4) fail(std::to_string(loops) + " boundary loops, expected 4");
  const long euler = long(nv) - edges + long(m.faces.size());
  if (euler != -2) fail("Euler characteristic " + std::to_string(euler) + ", expected -2");
}

std::vector<int> shuffle(DemoMesh& m, SplitMix64& rng) {
  const std::size_t nv = m.param.size();
  std::vector<int> old_of_new(nv);
  std::iota(old_of_new.begin(), old_of_new.end(), 0);
  for (std::size_t i = nv - 1; i > 0; --i) std::swap(old_of_new[i], old_of_new[rng.below(i + 1)]);
  std::vector<int> new_of_old(nv);
  DemoMesh out;
  for (std::size_t k = 0; k < nv; ++k) {
    new_of_old[old_of_new[k]] = int(k);
    out.param.push_back(m.param[old_of_new[k]]);
    out.margin.push_back(m.margin[old_of_new[k]]);
  }
  for (const std::vector<int>& f : m.faces) {
    const std::size_t r = rng.below(f.size());
    std::vector<int> g;
    for (std::size_t c = 0; c < f.size(); ++c) g.push_back(new_of_old[f[(c + r) % f.size()]]);
    out.faces.push_back(g);
  }
  for (std::size_t i = out.faces.size() - 1; i > 0; --i)
    std::swap(out.faces[i], out.faces[rng.below(i + 1)]);
  m = std::move(out);
  return new_of_old;
}

}  // namespace make_demo
