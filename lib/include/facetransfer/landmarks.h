// The 2 scale points and 14 landmarks of METHOD.md §1, and their file format
// `facetransfer-landmarks/1`.
#pragma once
#include "facetransfer/mesh.h"
#include <array>
#include <string>

namespace ft {

constexpr int kLandmarkCount = 14;

/// Names in METHOD.md order; index i is landmark id i+1.
extern const std::array<const char*, kLandmarkCount> kLandmarkNames;

/// 0-based landmark indices used by the method steps.
namespace lm {
constexpr int UpperRightEyelid = 4, LowerRightEyelid = 5;
constexpr int UpperLeftEyelid = 6, LowerLeftEyelid = 7;
constexpr int RightCheek = 8, LeftCheek = 9, NoseTip = 10;
constexpr int UpperLip = 11, LowerLip = 12, Chin = 13;
}  // namespace lm

struct Landmarks {
  std::string mesh;  ///< the mesh file name recorded in the file (informative)
  int forehead = -1, chin = -1;
  std::array<int, kLandmarkCount> vertex;
  Landmarks() { vertex.fill(-1); }
};

/// Reads a landmark file. Entries given as "position" are snapped to the
/// nearest vertex of `mesh`. \throw InputError listing every problem found.
Landmarks readLandmarks(const std::string& path, const Mesh& mesh);

/// Parses landmark JSON text (for files, the app's project, and fuzzing).
Landmarks parseLandmarks(const std::string& text, const std::string& file, const Mesh& mesh);

void writeLandmarks(const std::string& path, const Landmarks& lms);
std::string landmarksToJson(const Landmarks& lms);

/// Checks indices, duplicates, equal scale points, and that all points lie on
/// one connected piece of the mesh. \throw InputError naming the problems.
void validateLandmarks(const Landmarks& lms, const Mesh& mesh, const std::string& file);

}  // namespace ft
