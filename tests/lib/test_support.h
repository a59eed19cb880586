// Shared helpers for the core tests: small meshes made in code, paths to the
// project's own data and to ../shared (which may be absent).
#pragma once
#include "facetransfer/landmarks.h"
#include "facetransfer/mesh.h"

#include <string>

namespace ft::test {

/// The repository root and a fresh temporary folder (removed at exit).
std::string sourceDir();
std::string tempDir(const std::string& name);

/// ../shared/data/ict next to the repository, or "" when it is absent.
std::string ictDir();

/// A flat grid of (nx+1) x (ny+1) vertices and nx*ny quads in the xy plane,
/// spanning [0,w] x [0,h]; with UVs when `uv` is set.
Mesh gridMesh(int nx, int ny, double w, double h, bool uv = false);

}  // namespace ft::test
