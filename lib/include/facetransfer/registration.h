// Dense correspondence by non-rigid registration (issue 7; after Amberg et
// al. 2007, "Optimal step nonrigid ICP"): the base surface is deformed onto
// the target, landmarks only initializing the fit, and every target vertex
// then takes the base surface point the deformed base puts under it.
#pragma once
#include "facetransfer/matching.h"
#include "facetransfer/mesh.h"
#include "facetransfer/progress.h"
#include "facetransfer/regions.h"
#include <Eigen/Dense>
#include <array>
#include <optional>
#include <vector>

namespace ft {

/// Sides of the mouth and eye openings. A point on one side must never
/// correspond to a point on the other (upper lip to lower lip, ...).
enum SeamSide : signed char {
  NoSide = 0,
  UpperLipSide, LowerLipSide,
  UpperRightLidSide, LowerRightLidSide,
  UpperLeftLidSide, LowerLeftLidSide,
};
constexpr int kSeamSideCount = 7;

/// Seam sides from the mouth and eye openings' boundary loops. Each loop is
/// the one nearest the midpoint of its two landmarks (the lips' centres, one
/// eye's upper and lower lid), within 12% of the face length; its corners, its
/// two vertices farthest apart, cut it into an upper rim and a lower rim
/// (upper: the higher along chin -> forehead). A vertex within `reach` of a
/// rim along the surface takes that rim's side; others get NoSide. The
/// landmarks only name the openings, so moving them a few mm changes nothing.
/// `tris` may hold copies of a vertex (UV seams): `representative` maps each
/// vertex to the copy it is welded to, and copies get the same side.
std::vector<signed char> openingSides(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                                      const std::vector<int>& representative, const std::vector<int>& keyPoints,
                                      double reach);

/// The rims of one opening: its boundary vertices between the loop's two
/// corners (not included), the upper rim and the lower, each in order along
/// the boundary from corners[0] (on the face's right) to corners[1]. Both
/// are empty, and the corners -1, for an opening the face does not have
/// (closed over by triangles).
struct OpeningRims {
  std::vector<int> upper, lower;
  std::array<int, 2> corners{-1, -1};
};

/// The rims of the mouth, the right eye and the left eye, in that order,
/// found as openingSides finds them.
std::array<OpeningRims, 3> openingRims(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                                       const std::vector<int>& representative, const std::vector<int>& keyPoints);

/// An opening's size: corner to corner as a share of the face length
/// (forehead to chin), and the area of its loop fanned from its centre as a
/// share of the length squared; zero for an opening the face does not have.
/// The mouth, the right eye, the left eye.
struct OpeningSize {
  double width = 0, area = 0;
};
std::array<OpeningSize, 3> openingSizes(const Points& positions, const std::vector<int>& keyPoints,
                                        const std::array<OpeningRims, 3>& rims);

/// The face's triangles without the patches that close over its openings
/// (lib/src/closed_openings.cpp): for each opening `rims` lacks and the base
/// has, a patch grown from the middle of its two landmarks over triangles
/// that face the way it does, kept only where it stays interior and within
/// 0.9 of the base opening's width, folds away all round, is between half
/// and twice that width and spans at least half the base opening's area.
/// Failing that (eyes only), the same checks on a minimum cut round the
/// middle, or round a point near it, that follows folds and else the base's
/// outline, with a fold along 30% of it.
/// Without either, the triangles as given. The patch's outline is then the
/// opening's boundary loop for openingRims.
std::vector<std::array<int, 3>> reopenClosedOpenings(const Points& positions,
                                                     const std::vector<std::array<int, 3>>& tris,
                                                     const std::vector<int>& representative,
                                                     const std::vector<int>& keyPoints,
                                                     const std::array<OpeningRims, 3>& rims,
                                                     const std::array<OpeningSize, 3>& base);

/// An opening's middle: the centre of its loop by length, so that neither
/// mesh's spacing of vertices along the rims moves it. None for an opening
/// the face does not have.
std::optional<Vec3> openingCentre(const Points& positions, const OpeningRims& rims);

/// A point on a rim, between two of its vertices: (1 - t) a + t b.
struct RimPoint {
  int a = -1, b = -1;
  double t = 0;
};

/// An eye opening's middle, halfway between its corners.
struct LidMiddle {
  RimPoint upper, lower;  ///< where the upper and the lower rim cross it
  size_t fewest = 0;      ///< the vertices of the rim with fewer; 0: no opening
};

/// openingSides from rims already found (openingRims), which the eyelid
/// step needs as well.
std::vector<signed char> openingSides(const Points& positions, const std::vector<std::array<int, 3>>& tris,
                                      const std::vector<int>& representative, const std::array<OpeningRims, 3>& rims,
                                      double reach);

/// An opening only one face has (the other's closed over by triangles) is
/// no seam to keep: its sides become NoSide on both faces. Kept on one, they
/// barred that face's lid vertices from the other's vertices as fit goals
/// (a goal must lie on the same side), which left the lids held by closest
/// surface points alone. ICT cases with their eyes closed over (the bench's
/// closed-eyes), eyeBlink_L / _R on dev_moved 0.159 / 0.173 -> 0.157 /
/// 0.166; faces that both have every opening are unchanged.
void dropOneSidedSeams(std::vector<signed char>& a, std::vector<signed char>& b);

/// Per eye (right, left): its opening's middle.
std::array<LidMiddle, 2> lidsAcross(const Points& positions, const std::array<OpeningRims, 3>& rims);

struct RegistrationParams {
  /// Iterations of the first, global affine fit.
  int affineIterations = 8;
  /// Iterations of the last one, which reads the target's stretch by the
  /// surfaces alone (registration.cpp, stage 3); 0: the stretch is the map
  /// that best lays the base onto its fit, as long and wide as the
  /// landmarks. They settle within 4.
  int stretchReadIterations = 6;
  /// Bending stiffness relative to one data point, from stiff (the affine fit
  /// barely bends) to loose (follows the target), in geometric steps.
  double stiffnessStart = 6000, stiffnessEnd = 1200;
  /// 5 x 7 closest-point iterations: the ICT cases' E_rel needs ~35 of them
  /// (30 costs up to 0.003, 24 up to 0.006), while 4 to 8 steps give the
  /// same results; each step is a factorization.
  int stiffnessSteps = 5;
  int iterationsPerStep = 7;
  /// Landmark weight relative to one data point, at the first step. It
  /// decays as (stiffness ratio)^landmarkDecay, so landmarks start the fit
  /// and the surfaces finish it: misplaced landmarks then matter little.
  double landmarkWeight = 50, landmarkDecay = 3;
  /// In the affine stage, the landmarks' weight across the face (height and
  /// width) never falls below this; in depth, where they span only ~3 cm,
  /// it decays to landmarkWeight and the surfaces decide. The surfaces'
  /// point-to-plane pull leaves the along-surface placement to the
  /// landmarks and the openings' rims (rimAffineWeight); with neither, a
  /// target identity whose shape pulls it shorter than its landmarks
  /// (dev_remesh_id) lost its eyes (eyeBlink_L 0.070 -> 0.187). This weight
  /// holds where the target has all three openings; where one is closed
  /// over, closedInPlaneWeight.
  double landmarkInPlaneWeight = 300;
  /// The same where the target has an opening closed over: the rims left
  /// would hold the fit unevenly, and the landmarks lead alone (at 300, with
  /// the other rims at 200: closed-eyes + landmark noise, seed 7, eyeBlink_L
  /// / _R 0.131 / 0.133 -> 0.382 / 0.376).
  double closedInPlaneWeight = 1000;
  /// Per base rim vertex, the weight across the face that pulls it in the
  /// affine stage onto the closest point of the target's rim on its own
  /// side of the opening, where the target has all three openings. The
  /// rims do not depend on the landmarks: with the landmarks alone leading
  /// across the face (in-plane weight 1000), moving each by 3 to 6 mm
  /// (dev_remesh_id, seed 9) slid the fit up the smooth forehead by up to
  /// 4.6 mm and raised pooled E_rel 0.0285 -> 0.0497. With the rims at 100
  /// and the landmarks at 300, over ten draws the worst rise is 0.0083 /
  /// 0.0051 / 0.0041 (remesh / dense / moved; 0.0212 / 0.0066 / 0.0081
  /// before), clean 0.0285 / 0.0384 / 0.0281 -> 0.0266 / 0.0390 / 0.0278.
  /// Brows: dev_remesh_id 0.051 -> 0.042, dev_dense_id 0.080 -> 0.113 (with
  /// the landmarks kept at 1000, 0.107: the one affine map meets the
  /// openings rather than the brows, and stage 2's decayed landmarks do not
  /// take the brows the rest of the way). Bench board of 156 rows: 43
  /// better, 34 worse, mean 0.0360 -> 0.0354, worst 0.0670 -> 0.0601.
  /// 0: off.
  double rimAffineWeight = 100;
  /// The rims pull that map through each opening's centre (the mean of its
  /// base rim vertices onto the mean of their closest rim points, with
  /// their summed weight), not vertex by vertex: an opening's size and
  /// shape differ between identities more than the face's do, and the one
  /// affine map that met them misplaced the face's sides. Identities made
  /// from the ICT cases (bench/identity_cases.py), dev_remesh_id's offset
  /// negated: its face's sides were 8 mm too low on the base at 1.5x, and
  /// pooled E_rel 0.0463 -> 0.0437 (1x), 0.0812 -> 0.0773 (1.5x); the other
  /// 18 of those 21 rows and the 207-row board within 0.0013 (mean 0.0342
  /// -> 0.0343), the worst rise over ten landmark-noise draws unchanged
  /// (0.0088 / 0.0054 / 0.0039). One centre for all three openings did
  /// better on those identities (worst 0.0601) but let the noise back in
  /// (dev_remesh_id's worst rise 0.0137), as no rims at all (0.0143).
  bool rimAffineByCentre = true;
  /// Weight of stage 1b's prior that the affine map does not shear depth
  /// into the face's plane: the image of the face's depth axis stays
  /// perpendicular to the image of its plane (registration.cpp). Without
  /// it that shear rested on the landmarks, whose depth spans ~3 cm while
  /// the face's sides lie ~6 cm behind its front: on an identity made from
  /// dev_remesh_id's offset negated (bench/identity_cases.py) the fit of
  /// the sides was 2-3 mm too high, 5 mm with the landmarks moved 3 mm.
  /// The true maps of the ICT cases (from their truth) shear at most 0.01.
  /// At 1000 against 0: that identity 0.0437 -> 0.0330 and its worst rise
  /// over ten landmark-noise draws 0.0150 -> 0.0059; the 21 made identities
  /// mean 0.0418 -> 0.0390, worst 0.0773 -> 0.0594; the 207-row board 117
  /// rows better, 16 worse (by at most 0.0031), mean 0.0343 -> 0.0335, worst
  /// 0.0627 -> 0.0608; the plain cases 0.0267 / 0.0391 / 0.0279 -> 0.0266 /
  /// 0.0379 / 0.0267, their worst noise rise 0.0088 / 0.0054 / 0.0039 ->
  /// 0.0088 / 0.0053 / 0.0046. At 300 the made identity's rise is 0.0089.
  /// 0: off.
  double depthShearWeight = 1000;
  /// Affine iterations under that prior, after stage 1's.
  int depthShearIterations = 4;
  /// The four lid landmarks' share of landmarkWeight. The eye openings'
  /// rims already pull the base's lids onto the target's (boundaryWeight),
  /// so a lid landmark adds little where it is right and drags the lid where
  /// it is a few mm off: at 0.5 the worst eyeBlink over ten draws of 3 mm
  /// landmark noise fell from 0.150 to 0.141 (ICT cases), at 1.0 the plain
  /// cases' blinks are 0.004 to 0.006 better on dev_remesh_id. An eye the
  /// target has closed over takes closedLidLandmarkShare instead.
  double lidLandmarkShare = 0.5;
  /// The lid landmarks' share where the target's eye is closed over (a
  /// scan, a game head): no rim there to hold the lid while a landmark a few
  /// mm off drags it. Closed-eyes cases, worst eyeBlink over ten draws of
  /// 3 mm landmark noise (remesh / dense / moved): 0.133 / 0.134 / 0.154 at
  /// 0.5, 0.111 / 0.130 / 0.147 at 0.25, 0.096 / 0.143 / 0.155 at 0 (with
  /// nothing, the lids slide on the closed surface). At 1.0 the clean
  /// closed-eyes blinks were 0.127 / 0.115, 0.125 / 0.118, 0.157 / 0.166
  /// (before the covered normals; at 0.5 then 0.118 / 0.109, 0.124 / 0.118,
  /// 0.156 / 0.161).
  double closedLidLandmarkShare = 0.25;
  /// Weight of a base boundary vertex pulled onto the target's boundary.
  double boundaryWeight = 5;
  /// Weight of the target-to-base closest points in the non-rigid stage,
  /// per target vertex against a base vertex's own match. The base's
  /// matches only say where each base point should land, so a part of the
  /// target no base point comes near pulled on nothing, and the fit could
  /// cover it loosely. ICT cases (remesh / dense / moved), pooled E_rel
  /// 0.027 / 0.042 / 0.033 -> 0.028 / 0.038 / 0.031; 1.2x longer 0.052 /
  /// 0.044 / 0.038 -> 0.046 / 0.037 / 0.034; eyes closed over, dev_moved's
  /// eyeBlink_L / _R 0.156 / 0.161 -> 0.149 / 0.153. Of 111 bench rows
  /// (stretches, coarse, closed, ten landmark-noise draws) 75 better, 19
  /// worse (most by 0.001, remesh at 1500 vertices' eyeBlink_L 0.129 ->
  /// 0.143). 0: off.
  double reverseWeight = 1;
  /// A base rim vertex is pulled onto the target's rim (its own side of the
  /// opening) from up to this many times the matches' rejection distance
  /// (4x their median). At 1, a coarse target whose upper lid landmarks sat
  /// on its rims left the base's upper rims 2-3 mm off (~1.6 mm reach), out
  /// of reach for the whole fit: eyeBlink_L/R 0.321/0.381 on dev_dense_id
  /// at 2500 vertices with landmarks snapped to the nearest kept vertex;
  /// 0.131/0.134 at 2. Plain ICT cases unchanged (pooled 0.027/0.042/0.033).
  /// A fixed reach of 1.5% of the face length fixed it as well but pulled
  /// a full head's lids towards its eye sockets, where the fit is so close
  /// that the rejection distance is ~0.1 mm (left lashes' blink 0.39 ->
  /// 0.48). A target rim vertex takes the base's rim from the same reach in
  /// the final correspondence (at 1, 1500-vertex targets' eyeBlink_R:
  /// dev_dense_id with snapped landmarks 0.263, dev_remesh_id 0.207; at 2,
  /// 0.160 and 0.191; the other 109 bench rows within 0.0001), and so does
  /// an opening's corner that has no side (the base's opening, either rim).
  double rimReach = 2;
  /// Share of a base lip rim vertex's rim pull that goes to the target's
  /// lip at the same share of the rim's length from corner to corner (the
  /// rest to its closest point on the target's rim). The mouth's corners are
  /// its loop's two points farthest apart on every mesh, and the closest
  /// point alone leaves the fit free to slide along the lips. ICT cases,
  /// pooled E_rel at 0 / 1: 0.0276 / 0.0283, 0.0375 / 0.0376, 0.0310 /
  /// 0.0294, the worst noise rise 0.0040 / 0.0025, 0.0084 / 0.0081, 0.0034
  /// / 0.0010. The eyes keep the closest point: their corners are not as
  /// clear (dev_remesh_id's left eye's farthest rim vertex truly lies 1.2 mm
  /// along the lid), and by length its eyeBlink_L went 0.061 -> 0.070.
  double lipArcShare = 1;
  /// Weight of the target-to-base closest points in the affine fit (per
  /// target vertex, relative to the base-to-target ones after both are
  /// normalized by vertex count).
  double targetTermWeight = 1;
  /// At most this many target vertices, spread evenly over the surface, give
  /// that term (it fits 12 unknowns; a 100k target would otherwise ask 100k
  /// closest points in each affine iteration). Every target vertex still
  /// gets its own correspondence at the end.
  size_t affineTargetSamples = 20000;
  /// Displacement sizing for MotionScale::Auto (see shapeAwareMotion).
  double motionDeadZone = 0.06, motionFullAt = 0.12;
  /// The motion's rotation (TransferSetup): the landmarks' (Kabsch), turned
  /// by this share of the rotation that takes the base's key points onto
  /// where the fit put them. The fit holds a misplaced landmark back a
  /// little, so its key points turn less with the landmarks' noise, but
  /// they also carry the identities' differences, which the landmarks'
  /// rotation mostly averages out. With the vertex goals, ICT pooled E_rel
  /// 0.030/0.042/0.032 -> 0.029/0.042/0.031 and the worst noise rise 0.010
  /// -> 0.008 (share 1: remesh 0.032 and rise 0.007 on the four worst draws).
  double fitRotationShare = 0.5;
  /// Then the motion turns by this share of the way that lays the base's
  /// line between its eye openings' centres onto the target's: it does not
  /// depend on the landmarks, and eyes are level in every face. It fixes
  /// roll and yaw, not pitch (the eye line's own axis). Bench board (111
  /// rows): 33 better, 2 worse (at most +0.0025, dev_remesh_id at 1500
  /// even vertices); dev_moved 0.0294 -> 0.0288, 0.92x as wide and 1.18x
  /// as long 0.0457 -> 0.0418. At 1 the plain dev_dense_id got worse
  /// (0.0376 -> 0.0379) and the dev_moved stretches mixed. 0: off. Where
  /// the line disagrees with the landmarks' turn by more than 1.5 degrees
  /// the share fades, to none at 2, unless the mouth's corners tilt as the
  /// eyes do: alone, the eyes' tilt is a face with one eye higher than the
  /// other, not a pose (eyeLineTurn).
  double eyeLineShare = 0.5;
  /// Then it turns about the target's eye line (pitch, which that line
  /// cannot see) by this share of the way that lays the base's line from
  /// its eyes' midpoint to its mouth's centre onto the target's. The
  /// identities' own pitch comes with it (ICT's: -0.3 to 2.2 degrees from
  /// the base's), so only a part. Bench board (111 rows): 34 better, 27
  /// worse (at most +0.0049, dev_moved 15% shorter); the stretched
  /// dev_dense_id's worst noise rise 0.0099 -> 0.0081. At 0.5 plain
  /// dev_moved went 0.0288 -> 0.0322. 0: off.
  double mouthPitchShare = 0.25;
  /// The motion's stretch axes snap to the target file's axes, or else the
  /// face's (from the base's landmarks), within this angle (snapStretchAxes).
  /// ICT cases stretched 1.2x along the file's axes, pooled E_rel
  /// (remesh/dense/moved): 0.056/0.056/0.051 -> 0.052/0.044/0.038; a head
  /// turned 35 degrees, then stretched 0.054/0.062/0.054 -> 0.048/0.042/0.039;
  /// deeper, then turned (the face's axes) 0.034/0.052/0.039 ->
  /// 0.033/0.054/0.039. Read by the surfaces (stretchReadIterations),
  /// dev_dense_id's stretch turned with its head lies 16 degrees off the
  /// file's y, its own profile read as shear: 20 takes it. 0: off.
  double stretchSnapDeg = 20;
  /// Closest points whose normals differ by more than this are ignored.
  double maxNormalAngleDeg = 60;
  /// In the non-rigid stage a base vertex's goal is a target vertex: the
  /// one nearest in position and normal (|p - q|^2 + w^2 |n - m|^2, w this
  /// weight in common-frame units, the base's normal taken from the
  /// affinely fitted base, so before any bending). A closest surface point
  /// only says how far off the surface a vertex is, so nothing but the
  /// landmarks held the fit along it, and misplaced landmarks dragged it
  /// there; a vertex goal also says where along the surface a point
  /// belongs. ICT cases (remesh/dense/moved), pooled E_rel
  /// 0.032/0.041/0.035 -> 0.030/0.042/0.032 and the worst rise under 3 mm
  /// landmark noise (ten draws) 0.012 -> 0.010 (w = 0: 0.031/0.042/0.033,
  /// rise 0.012); the dense target's brows lose (0.076 -> 0.100).
  /// Negative: closest surface points.
  double goalNormalWeight = 0.3;
  /// The fit area (TransferSetup): the vertices within this many face
  /// lengths (forehead to chin) of a landmark along the surface; 0 for all.
  /// The back of a head differs between identities and says nothing about
  /// where the face is, yet the whole-surface fit gave it a say in the
  /// face's alignment: on the ICT cases leaving it out took pooled E_rel
  /// from 0.034/0.049/0.042 to 0.032/0.041/0.035 and the worst rise under
  /// landmark noise from 0.019 to 0.012 (1.0: 0.042 and 0.016; 0.7: 0.042).
  double fitReach = 0.85;
  /// How much further the target's fit area reaches than the base's (1:
  /// as far, each by its own face length). An identity's face takes up
  /// more or less of its head than the base's, so the two cuts fall at
  /// different places. Further on the target, pooled E_rel gains and the
  /// blinks lose: at 1.1, identities made from the ICT cases
  /// (bench/identity_cases.py, 21 rows) mean 0.0418 -> 0.0406, plain
  /// cases 0.0267 / 0.0391 / 0.0279 -> 0.0260 / 0.0388 / 0.0274, but 108
  /// of the 207 board rows blink worse by over 0.002 (22 better), and five
  /// more dev_dense_id rows at 5000 snapped vertices with landmark noise
  /// pass 0.15 (0.151 / 0.152); at 1.2 a closed mouth's noise rise is
  /// 0.0138, at 2 (the whole target) the plain cases' 0.0105 / 0.0106.
  double targetReachRatio = 1.0;
  /// Where the target is coarser than the fit by this factor (the mean
  /// length of a target vertex's edges against that of the fitted base
  /// triangle under it), a target vertex takes the fit's point straight
  /// along its own normal rather than the closest one. A coarse target's
  /// triangles are chords of its surface and the fit bends along them, so
  /// near a vertex (which lies on the surface) the fit runs above or below
  /// it, and on a curved lid the closest fit point slides towards the fold.
  /// ICT cases: dev_moved at 2500 / 5000 vertices (landmarks snapped)
  /// eyeBlink_L 0.166 / 0.159 -> 0.125 / 0.126; eyes closed over, blinks
  /// 0.112 / 0.107, 0.120 / 0.109, 0.149 / 0.153 -> 0.099 / 0.094, 0.116 /
  /// 0.104, 0.146 / 0.149 (remesh / dense / moved); plain pooled unchanged;
  /// dev_dense_id at 5000 snapped vertices 0.114 / 0.122 -> 0.122 / 0.131.
  /// At 1.5 the plain remesh's pooled 0.0276 -> 0.0281. 0: closest points only.
  double normalShotRatio = 2;
};

/// One side of the fit: positions in the common frame, triangles, seam sides
/// and the 16 key points (14 landmarks, forehead, chin).
struct RegistrationInput {
  const Points* positions = nullptr;
  const std::vector<std::array<int, 3>>* tris = nullptr;
  std::vector<signed char> sides;
  std::vector<int> keyPoints;
  /// Per key point, its share of the landmark weight; empty for 1 each.
  std::vector<double> keyPointShares;
  /// Per vertex, whether its surface takes part in the fit (the fit area;
  /// empty: all). Base vertices outside are carried along by the stiffness
  /// alone, target vertices outside pull on nothing; every target vertex
  /// still gets a correspondence.
  std::vector<char> fit;
  /// The mouth's rims (openingRims), for lipArcShare; empty: none.
  OpeningRims lips;
  /// The model file's axes in the common frame (columns): a face is
  /// modelled, and stretched, along them (depthShearWeight).
  Eigen::Matrix3d fileAxes = Eigen::Matrix3d::Identity();
};

struct Registration {
  Points fittedBase;             ///< base vertices after the fit (common frame)
  Correspondence targetToBase;   ///< every target vertex on the (undeformed) base surface
  /// Linear part of the affine map that best lays the base onto the target's
  /// surface, the landmarks all but left out (stretchReadIterations): how
  /// the target is stretched relative to the base, beyond the landmarks'
  /// similarity.
  Eigen::Matrix3d linear = Eigen::Matrix3d::Identity();
};

/// How base displacements are sized for the target.
enum class MotionScale {
  Similarity,  ///< by the landmarks' similarity scale (as METHOD.md)
  Affine,      ///< by the registration's whole affine map
  Auto,        ///< affine stretches kept, identity-sized differences dropped (shapeAwareMotion)
};

/// The linear map carrying a base displacement into the target, from the
/// fitted map M (target units per base unit, rotation included).
/// A face is "the same size" when M's scale (its middle singular value, so
/// that one stretched axis does not count as size) is within 10% of a common unit
/// ratio (1, 10, 100, 1000, 2.54 and their inverses...): it then gets the base's
/// motion in that unit, since two adult heads that differ by a few percent
/// move their skin by about the same amount (ICT's identity-independent
/// expression deltas encode this too). A stretch along an axis that clearly
/// exceeds identity variation (more than `fullAt`) is carried over whole, with
/// a linear ramp from `deadZone`. Rotation is always kept.
Eigen::Matrix3d shapeAwareMotion(const Eigen::Matrix3d& M, double deadZone = 0.06, double fullAt = 0.12);

/// The symmetric stretch S with its clear axes (those more than `minStretch`
/// from its middle value) turned onto the nearest axis of the first of
/// `frames` (rotations, axes as columns) that has one within `maxAngleDeg`;
/// the lengths along the axes are kept. A fitted stretch carries the
/// identities' differences as well, which tilt its axes (a 1.2x stretch read
/// with a shear of 0.04 is ~11 degrees off), while real stretches lie along
/// the target file's axes (a DCC's non-uniform scale) or the face's own.
Eigen::Matrix3d snapStretchAxes(const Eigen::Matrix3d& S, const std::vector<Eigen::Matrix3d>& frames,
                                double minStretch, double maxAngleDeg);

Registration registerBaseToTarget(const RegistrationInput& base, const RegistrationInput& target,
                                  const RegistrationParams& params = {},
                                  const ProgressFn& progress = {});

}  // namespace ft
