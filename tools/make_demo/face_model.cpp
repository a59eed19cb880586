#include "face_model.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>

namespace make_demo {
namespace {

constexpr double kPi = 3.14159265358979323846;

double sq(double x) { return x * x; }
double clamp01(double x) { return std::min(1.0, std::max(0.0, x)); }
double smoothstep(double x) {
  x = clamp01(x);
  return x * x * (3.0 - 2.0 * x);
}
/// Compact bump: 1 at r = 0, 0 (with zero slope) for r >= 1; |d/dr| <= 1.54.
double bump(double r) { return r < 1.0 ? sq(1.0 - r * r) : 0.0; }
double gauss(double x) { return std::exp(-x * x); }

// The barrel under the features: elliptic cross-sections, narrowing towards the chin and
// the top of the forehead, receding below the chin. Analytic partials give its normal.
struct Barrel {
  Vec3 p, du, dv;
};

Barrel barrel(const Identity& id, UV q) {
  const double th = q.u / layout::kA0;
  const double v = q.v;
  const double q1 = std::max(0.0, -v - 1.0) / 7.0;
  const double q2 = std::max(0.0, v - 5.0) / 4.3;
  const double r = 1.0 - id.jaw_narrow * q1 * q1 - 0.06 * q2 * q2;
  const double dr = 2.0 * id.jaw_narrow * q1 / 7.0 - 2.0 * 0.06 * q2 / 4.3;
  const double c = 1.0 - 0.35 * sq(v / 10.0);
  const double dc = -0.007 * v;
  const double m = sq(std::max(0.0, -v - 7.0));
  const double dm = -2.0 * std::max(0.0, -v - 7.0);
  const double kChinRecede = 0.25;
  Barrel b;
  b.p = Vec3(id.width * r * std::sin(th), id.y_offset + id.height * v,
             id.depth * c * std::cos(th) - kChinRecede * m);
  b.du = Vec3(id.width * r * std::cos(th) / layout::kA0, 0.0,
              -id.depth * c * std::sin(th) / layout::kA0);
  b.dv = Vec3(id.width * dr * std::sin(th), id.height,
              id.depth * dc * std::cos(th) - kChinRecede * dm);
  return b;
}

/// Facial features as a height (cm) along the barrel normal. Smooth everywhere.
double feature_height(const Identity& id, UV p) {
  const double u = p.u, v = p.v, au = std::fabs(u);
  double h = 0.0;

  // Nose: a ridge from the root between the eyes to the tip, falling steeply below it.
  const double vt = 0.35, vr = 3.6;
  const double tip = 2.4 * id.nose, root = 0.35 * id.nose;
  double ridge;
  if (v <= vt)
    ridge = tip * gauss((vt - v) / 0.8);
  else if (v <= vr)
    ridge = root + (tip - root) * (1.0 - smoothstep((v - vt) / (vr - vt)));
  else
    ridge = root * gauss((v - vr) / 1.2);
  const double width = id.nose_width * (0.55 + 0.45 * clamp01((vr - v) / (vr - vt)));
  h += ridge * gauss(u / width);
  h += 0.75 * id.nose * gauss((au - 1.2) / 0.5) * gauss((v + 0.1) / 0.5);  // alae

  // Brow ridge, arched over each eye, joined at the glabella.
  const double vb = layout::kBrowV + 0.25 * gauss((au - 3.0) / 2.0);
  h += 0.45 * id.brow * gauss((v - vb) / 0.75) * std::exp(-std::pow((au - 3.0) / 3.4, 4));

  // Eye sockets, with the eyeball pushing the lids forward.
  h -= 0.5 * id.socket * gauss((au - layout::kEyeU) / 1.8) * gauss((v - 3.5) / 1.3);
  h += 0.3 * gauss((au - layout::kEyeU) / 1.3) * gauss((v - layout::kEyeV) / 0.75);

  // Cheeks.
  h += 0.55 * id.cheek * gauss((au - 4.3) / 1.8) * gauss((v + 0.3) / 1.6);

  // Muzzle, lips and the crease where the lips meet.
  const double dm = v - layout::kMouthV;
  h += 0.55 * gauss(u / 3.0) * gauss(dm / 1.9);
  h += 0.45 * id.lips * std::exp(-std::pow(u / 2.3, 4)) * gauss((dm - 0.45) / 0.55);
  h += 0.5 * id.lips * std::exp(-std::pow(u / 2.1, 4)) * gauss((dm + 0.55) / 0.6);
  h -= 0.12 * std::exp(-std::pow(u / 2.4, 4)) * gauss(dm / 0.2);

  // Labiomental fold and chin.
  h -= 0.2 * gauss(u / 1.6) * gauss((v + 5.2) / 0.55);
  h += 0.7 * id.chin * gauss(u / 1.7) * gauss((v + 7.0) / 1.3);
  return h;
}

Vec3 rotate_x(const Vec3& p, const Vec3& pivot, double angle) {
  const Vec3 d = p - pivot;
  const double c = std::cos(angle), s = std::sin(angle);
  return pivot + Vec3(d.x(), c * d.y() - s * d.z(), s * d.y() + c * d.z());
}

// --- Expression fields. Each is a map of the parameter domain (plus, for some, an offset
// along the neutral normal), so the same material point moves the same way on any identity.

/// jawOpen weight: 1 on the jaw, 0 above the mouth; it jumps across the slit by j(u)
/// (1 at the midline, 0 at the corners), so the corners stay together and the lips part.
double jaw_weight(UV p) {
  const Slit& m = slits()[kMouth];
  const double kSigma = 1.3;
  const double b = 0.5 * (1.0 - std::tanh((p.v - m.vc) / kSigma));  // 1 below, 0 above
  const double xi = (p.u - m.uc) / m.half_len;
  const double j = std::fabs(xi) < 1.0 ? 1.0 - xi * xi : 0.0;
  if (p.v > m.vc) return b * (1.0 - j);
  return 1.0 - (1.0 - b) * (1.0 - j);
}

UV smile_map(UV p, double side, double* bulge) {
  const Slit& m = slits()[kMouth];
  const double cu = side * m.half_len, cv = m.vc;
  const double g = bump(std::hypot(p.u - cu, p.v - cv) / 1.8);
  const double kAmp = 0.6, kAngle = 35.0 * kPi / 180.0;
  *bulge = 0.12 * g;
  return {p.u + side * kAmp * std::cos(kAngle) * g, p.v + kAmp * std::sin(kAngle) * g};
}

/// eyeBlink: points above the eye's centre line slide down in v so that the upper lid
/// boundary lands exactly on the lower one; the pull fades out 1.2 units above the lid
/// and 0.25 beyond the corners. v only decreases and stays monotone, so nothing folds.
UV blink_map(UV p, const Slit& e) {
  if (p.v <= e.vc) return p;
  double a, top;
  if (e.in_span(p.u)) {
    a = e.upper(p.u) + e.lower(p.u);
    top = e.vc + e.upper(p.u);
  } else {
    const double d = p.u < e.u0() ? e.u0() - p.u : p.u - e.u1();
    a = 2.0 * e.corner * (1.0 - smoothstep(d / 0.25));
    top = e.vc + e.corner;
  }
  const double kReach = 1.2;
  const double x = std::max(0.0, p.v - top) / kReach;
  return {p.u, p.v - a * bump(x)};
}

UV brow_inner_up_left_map(UV p) {
  const double g = bump(std::hypot((p.u - 1.4) / 1.9, (p.v - 5.5) / 1.5));
  return {p.u, p.v + 0.46 * g};
}

UV mouth_left_map(UV p) {
  const double x = p.u / 5.0, y = (p.v - layout::kMouthV) / 2.2;
  const double gx = std::fabs(x) < 1.0 ? sq(1.0 - std::pow(x, 4)) : 0.0;
  return {p.u + 0.7 * gx * bump(std::fabs(y)), p.v};
}

double cheek_puff_height(UV p) {
  const double cu = 4.0, cv = -1.6;
  const double r = std::hypot(std::fabs(p.u) - cu, 1.1 * (p.v - cv)) / 2.4;
  return 0.5 * bump(r);
}

}  // namespace

double Slit::upper(double u) const {
  const double xi = (u - uc) / half_len;
  if (std::fabs(xi) >= 1.0) return corner;
  return corner + (upper_max - corner) * std::pow(1.0 - xi * xi, upper_pow);
}

double Slit::lower(double u) const {
  const double xi = (u - uc) / half_len;
  if (std::fabs(xi) >= 1.0) return corner;
  return corner + (lower_max - corner) * std::pow(1.0 - xi * xi, lower_pow);
}

const std::array<Slit, 3>& slits() {
  // Eyes 3 units wide with ~0.94 units between the lids at the centre (about 1 cm);
  // mouth 4.8 wide, 0.08 open at the midline and 0.02 at the corners.
  static const std::array<Slit, 3> s = {{
      {-layout::kEyeU, layout::kEyeV, 1.5, 0.52, 0.42, 0.02, 0.8, 1.0, 1.6, 0.9},
      {layout::kEyeU, layout::kEyeV, 1.5, 0.52, 0.42, 0.02, 0.8, 1.0, 1.6, 0.9},
      {0.0, layout::kMouthV, 2.4, 0.04, 0.04, 0.01, 1.0, 1.0, 1.3, 1.0},
  }};
  return s;
}

bool in_face_mask(UV p) {
  return sq(p.u / layout::kMaskU) + sq((p.v - layout::kMaskVc) / layout::kMaskV) <= 1.0;
}

Identity base_identity() {
  return {"base", 7.6, 1.08, 9.0, 0.0, 0.30, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0};
}
Identity target_identity() {
  return {"target", 7.9, 1.03, 9.4, -0.2, 0.24, 1.15, 0.88, 1.25, 0.8, 1.2, 0.85, 1.2};
}
Identity coarse_identity() {
  return {"target_coarse", 7.3, 1.12, 8.7, 0.15, 0.36, 0.85, 1.15, 0.8, 1.3, 0.85, 1.2, 0.85};
}

Vec3 surface(const Identity& id, UV p) {
  const Barrel b = barrel(id, p);
  return b.p + feature_height(id, p) * b.du.cross(b.dv).normalized();
}

Vec3 surface_normal(const Identity& id, UV p) {
  const double e = 1e-5;
  const Vec3 du = surface(id, {p.u + e, p.v}) - surface(id, {p.u - e, p.v});
  const Vec3 dv = surface(id, {p.u, p.v + e}) - surface(id, {p.u, p.v - e});
  return du.cross(dv).normalized();
}

const std::vector<Expression>& all_expressions() {
  static const std::vector<Expression> all = {
      Expression::kJawOpen,   Expression::kMouthSmileL,   Expression::kMouthSmileR,
      Expression::kEyeBlinkL, Expression::kEyeBlinkR,     Expression::kBrowInnerUpL,
      Expression::kMouthLeft, Expression::kCheekPuff,
  };
  return all;
}

const char* expression_name(Expression e) {
  switch (e) {
    case Expression::kJawOpen: return "jawOpen";
    case Expression::kMouthSmileL: return "mouthSmile_L";
    case Expression::kMouthSmileR: return "mouthSmile_R";
    case Expression::kEyeBlinkL: return "eyeBlink_L";
    case Expression::kEyeBlinkR: return "eyeBlink_R";
    case Expression::kBrowInnerUpL: return "browInnerUp_L";
    case Expression::kMouthLeft: return "mouthLeft";
    case Expression::kCheekPuff: return "cheekPuff";
  }
  return "?";
}

Vec3 expressed(const Identity& id, Expression e, UV p) {
  switch (e) {
    case Expression::kJawOpen: {
      // Rotation about a left-right axis behind the face, below the ears; 0.14 rad drops
      // the lower lip about 1.5 cm.
      const Vec3 pivot(0.0, id.y_offset - 0.8 * id.height, id.depth - 9.5);
      return rotate_x(surface(id, p), pivot, 0.14 * jaw_weight(p));
    }
    case Expression::kMouthSmileL:
    case Expression::kMouthSmileR: {
      double bulge = 0.0;
      const UV q = smile_map(p, e == Expression::kMouthSmileL ? 1.0 : -1.0, &bulge);
      return surface(id, q) + bulge * surface_normal(id, q);
    }
    case Expression::kEyeBlinkL: return surface(id, blink_map(p, slits()[kLeftEye]));
    case Expression::kEyeBlinkR: return surface(id, blink_map(p, slits()[kRightEye]));
    case Expression::kBrowInnerUpL: return surface(id, brow_inner_up_left_map(p));
    case Expression::kMouthLeft: return surface(id, mouth_left_map(p));
    case Expression::kCheekPuff:
      return surface(id, p) + cheek_puff_height(p) * surface_normal(id, p);
  }
  return surface(id, p);
}

const std::array<LandmarkDef, 14>& landmark_defs() {
  using namespace layout;
  const Slit& re = slits()[kRightEye];
  const Slit& le = slits()[kLeftEye];
  static const std::array<LandmarkDef, 14> defs = {{
      {1, "outer_right_eyebrow", {-5.5, 5.0}, -1},
      {2, "inner_right_eyebrow", {-1.3, 5.55}, -1},
      {3, "outer_left_eyebrow", {5.5, 5.0}, -1},
      {4, "inner_left_eyebrow", {1.3, 5.55}, -1},
      {5, "upper_right_eyelid", {re.uc, re.vc + re.upper(re.uc)}, 2 * kRightEye + 1},
      {6, "lower_right_eyelid", {re.uc, re.vc - re.lower(re.uc)}, 2 * kRightEye},
      {7, "upper_left_eyelid", {le.uc, le.vc + le.upper(le.uc)}, 2 * kLeftEye + 1},
      {8, "lower_left_eyelid", {le.uc, le.vc - le.lower(le.uc)}, 2 * kLeftEye},
      {9, "right_cheek", {-4.3, -0.2}, -1},
      {10, "left_cheek", {4.3, -0.2}, -1},
      {11, "nose_tip", {0.0, 0.35}, -1},
      {12, "upper_lip", {0.0, kMouthV + 0.75}, -1},
      {13, "lower_lip", {0.0, kMouthV - 0.85}, -1},
      {14, "chin", {0.0, -7.4}, -1},
  }};
  return defs;
}

UV forehead_scale_point() {
  // On the midline, a third of the way from the brow line to the top of the face area
  // (the rule of the ICT data: the top of the face area stands in for the hairline).
  const double top = layout::kMaskVc + layout::kMaskV;
  return {0.0, layout::kBrowV + (top - layout::kBrowV) / 3.0};
}

}  // namespace make_demo
