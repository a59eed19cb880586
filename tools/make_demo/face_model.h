// The synthetic demo head: one parametric face surface per identity, and expressions
// defined on the shared parameter domain so that every identity moves the same material
// point the same way. Used only by tools/make_demo to write data/demo.
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

namespace make_demo {

using Vec3 = Eigen::Vector3d;

/// A point of the parameter domain. Near the front of the base face one unit is about
/// one centimetre; +u is the subject's left (+x), +v is up (+y).
struct UV {
  double u = 0.0;
  double v = 0.0;
};

// === Layout (identity independent)

namespace layout {
constexpr double kUMax = 8.4;   ///< domain is [-kUMax, kUMax] x [kVMin, kVMax]
constexpr double kVMin = -9.6;
constexpr double kVMax = 9.3;
constexpr double kA0 = 7.6;     ///< azimuth of the underlying barrel: theta = u / kA0
constexpr double kEyeV = 3.45;  ///< centre line of both eye openings
constexpr double kEyeU = 3.3;   ///< |u| of the eye centres
constexpr double kMouthV = -3.15;
constexpr double kBrowV = 5.1;  ///< brow line (landmarks 1-4 are near it)
// The metric's face area: an ellipse of the domain, leaving a rim at the border.
constexpr double kMaskU = 7.4;
constexpr double kMaskVc = -0.15;
constexpr double kMaskV = 8.6;
}  // namespace layout

/// A hole of the surface: an eye opening or the mouth slit. Its upper boundary is
/// v = vc + upper(u), its lower boundary v = vc - lower(u), for u in [u0(), u1()]. The
/// corners keep a gap of 2 * corner, so the upper and lower boundary never share a vertex.
struct Slit {
  double uc, vc, half_len;
  double upper_max, lower_max, corner;
  double upper_pow, lower_pow;  ///< shape of the opening: corner + (max - corner) (1 - xi^2)^pow
  double grid_radius;  ///< how far above/below the mesh rows are warped to open it
  double ext_radius;   ///< how far beyond a corner the rows return to their spacing
  double u0() const { return uc - half_len; }
  double u1() const { return uc + half_len; }
  bool in_span(double u) const { return u >= u0() && u <= u1(); }
  double upper(double u) const;  ///< half-opening above the centre line (any u: corner outside)
  double lower(double u) const;
};

enum SlitId { kRightEye = 0, kLeftEye = 1, kMouth = 2 };
const std::array<Slit, 3>& slits();

/// True where the metric counts a vertex (the front face, without the outer rim).
bool in_face_mask(UV p);

// === Identities

struct Identity {
  std::string name;
  double width;       ///< half-width scale of the barrel (cm)
  double height;      ///< cm per unit of v
  double depth;       ///< front depth of the barrel (cm)
  double y_offset;    ///< cm
  double jaw_narrow;  ///< how much the lower face narrows towards the chin (0..1)
  double nose, nose_width, brow, cheek, chin, lips, socket;  ///< feature scales (1 = base)
};

Identity base_identity();
Identity target_identity();
Identity coarse_identity();

/// Neutral surface point of an identity (cm, base frame).
Vec3 surface(const Identity& id, UV p);
/// Unit outward normal of surface(id, .) at p.
Vec3 surface_normal(const Identity& id, UV p);

// === Expressions

enum class Expression {
  kJawOpen,
  kMouthSmileL,
  kMouthSmileR,
  kEyeBlinkL,
  kEyeBlinkR,
  kBrowInnerUpL,
  kMouthLeft,
  kCheekPuff,
};
const std::vector<Expression>& all_expressions();
const char* expression_name(Expression e);
/// Position of the material point p of identity id under expression e (cm, base frame).
Vec3 expressed(const Identity& id, Expression e, UV p);

// === Landmarks (METHOD.md §1), as parameter points

struct LandmarkDef {
  int id;
  const char* name;
  UV at;
  int margin;  ///< -1, or the hole boundary it must lie on: slit * 2 + (1 = upper side)
};
const std::array<LandmarkDef, 14>& landmark_defs();
UV forehead_scale_point();

}  // namespace make_demo
