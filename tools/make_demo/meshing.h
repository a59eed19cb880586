// Meshes of the parameter domain with the eye and mouth holes: a quad grid for the base
// and a jittered triangular lattice (another resolution, another connectivity) for the
// targets. Both conform to the same hole boundaries in parameter space.
#pragma once

#include "face_model.h"

#include <cstdint>
#include <vector>

namespace make_demo {

/// splitmix64 (Steele, Lea, Flood 2014): tiny, and the same sequence on every machine.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, 1), 53 bits.
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [0, n).
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(next() % n); }

 private:
  std::uint64_t state_;
};

struct DemoMesh {
  std::vector<UV> param;   ///< per vertex: its material point
  std::vector<int> margin; ///< per vertex: -1, or slit * 2 + (1 = upper side) on a hole boundary
  std::vector<std::vector<int>> faces;  ///< counter-clockwise seen from the front (+z)
};

/// Base mesh: quads on a piecewise uniform grid of about `spacing` parameter units.
DemoMesh make_quad_grid(double spacing);
/// Target mesh: triangles between rows of a jittered, row-offset lattice.
DemoMesh make_tri_lattice(double spacing, std::uint64_t seed);

/// Throws std::runtime_error if a face is inverted or degenerate in parameter space, or if
/// the mesh is not one component with 4 boundary loops (border, 2 eyes, mouth).
void check_topology(const DemoMesh& m, const char* what);

/// Randomly permutes vertex order, face order and the starting corner of each face.
/// Returns new_index[old_index].
std::vector<int> shuffle(DemoMesh& m, SplitMix64& rng);

}  // namespace make_demo
