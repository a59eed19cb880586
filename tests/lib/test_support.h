// Shared helpers for the core tests: small meshes made in code, paths to the
// project's own data and to ../shared (which may be absent).
#pragma once
#include "facetransfer/base_model.h"
#include "facetransfer/landmarks.h"
#include "facetransfer/error.h"
#include "facetransfer/mesh.h"
#include "facetransfer/transfer.h"

#include <gtest/gtest.h>

#include <string>

namespace ft::test {

/// The repository root and a fresh temporary folder (removed at exit).
std::string sourceDir();
std::string tempDir(const std::string& name);

/// ../shared/data/ict next to the repository, or "" when it is absent.
std::string ictDir();

/// The project's demo data (data/demo), its base model and the base's
/// landmarks, each loaded once.
std::string demoDir();
const BaseModel& demoBase();
const Landmarks& demoLandmarks();

/// A flat grid of (nx+1) x (ny+1) vertices and nx*ny quads in the xy plane,
/// spanning [0,w] x [0,h]; with UVs when `uv` is set.
Mesh gridMesh(int nx, int ny, double w, double h, bool uv = false);

/// A "face" for tests: a gently curved sheet (nx x ny quads over
/// [0,1] x [0,1.2]) with a mouth slit along y = 0.4 for x in (0.3, 0.7): the
/// slit's vertices are doubled, the lower copies 0.002 below the upper, so
/// the lips are close in space but far apart along the surface. `lms` gets
/// 14 spread landmarks with upper lip = slit top, lower lip = slit bottom.
Mesh slitFace(int nx, int ny, Landmarks* lms = nullptr);

/// METHOD.md's vertex method (the default is the registration method).
inline Settings vertexMethod() {
  Settings s;
  s.method = Method::Vertex;
  return s;
}

/// A file's bytes, and a file made of bytes (test fixtures).
std::string slurp(const std::string& path);
void spit(const std::string& path, const std::string& bytes);

/// Runs f and expects an InputError for `file` whose message names it and has `part`.
template <typename F>
void expectInputError(F f, const std::string& file, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "no InputError (wanted '" << part << "')";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.file(), file);
    EXPECT_NE(what.find(file), std::string::npos) << what;
    EXPECT_NE(what.find(part), std::string::npos) << "expected '" << part << "' in: " << what;
  }
}

/// The 14 landmarks' vertices, then the forehead and chin scale points, as
/// the registration's key points are ordered.
std::vector<int> keyPoints(const Landmarks& l);

/// 0..n-1: every vertex its own representative (a mesh without UV seams).
std::vector<int> identity(size_t n);

/// Every landmark and scale point moved to a vertex about 3 mm away (on the
/// ICT base's 146 mm face length, scaled to the target's own): the bench's
/// landmark noise, drawn by `seed`.
Landmarks jittered(const Mesh& target, Landmarks l, unsigned seed);

/// Target vertex v's point on the base under c: its base triangle's
/// vertices by their weights.
Vec3 basePoint(const Correspondence& c, const Points& base, size_t v);

/// The vertex of m nearest p; on a tie (coincident copies) the lowest index,
/// or `preferred` where it is among the nearest.
int nearestVertex(const Mesh& m, const Vec3& p, int preferred = 0);

/// A random permutation of 0..n-1 (fixed seed).
std::vector<int> permutation(size_t n, unsigned seed);

/// The mesh with vertex i moved to position perm[i] (faces remapped).
Mesh permuted(const Mesh& m, const std::vector<int>& perm);
/// The same landmarks on that permuted mesh.
Landmarks permuted(const Landmarks& l, const std::vector<int>& perm);

}  // namespace ft::test
