// Per-vertex error heatmaps with VTK, shared by `facetransfer eval
// --heatmap` (offscreen PNGs) and the desktop app's target view, so both
// show the same colours for the same error. VTK but no Qt: the command-line
// tool links this without pulling in Qt, and lib/ stays free of both.
#pragma once
#include "facetransfer/landmarks.h"
#include "facetransfer/mesh.h"

#include <vtkSmartPointer.h>

#include <memory>
#include <string>
#include <vector>

class vtkLookupTable;
class vtkScalarBarActor;
class vtkUnsignedCharArray;

namespace ftrender {

/// Vertices outside the face mask are not scored: they are drawn in this grey.
constexpr unsigned char kUnscoredGrey[3] = {200, 200, 200};

/// The error colour map on [0, maxError]: blue (no error) through green and
/// yellow to red; errors above maxError take the top colour.
vtkSmartPointer<vtkLookupTable> errorLookupTable(double maxError);

/// One RGB colour per vertex: the map's colour where mask[i] is set (every
/// vertex when `mask` is empty), kUnscoredGrey elsewhere.
vtkSmartPointer<vtkUnsignedCharArray> errorColors(const std::vector<double>& errors, const std::vector<char>& mask,
                                                  vtkLookupTable* lut);

/// A vertical colour bar for `lut` with 5 labels, for a renderer's right edge.
vtkSmartPointer<vtkScalarBarActor> errorScalarBar(vtkLookupTable* lut, const std::string& title);

/// "error (mm)", or "error (mesh units)" when the units are unknown.
std::string errorBarTitle(const std::string& units);

/// The colour scale when none is given: the 95th percentile of the errors;
/// when every error is 0 (a perfect prediction), the 95th percentile of the
/// true motion, so that the picture is uniformly cold rather than undefined.
double defaultErrorScale(const std::vector<double>& errors, const std::vector<double>& motion);

/// Which way the face looks: `forward` points out of the face (towards a
/// viewer in front of it), `up` from chin to forehead. Both unit length.
struct ViewFrame {
  ft::Vec3 forward = ft::Vec3::UnitZ();
  ft::Vec3 up = ft::Vec3::UnitY();
};

/// From the landmarks: forward = (left eye - right eye) x (forehead - chin),
/// each eye being the middle of its two eyelid landmarks; up = forehead -
/// chin without its forward part. Throws ft::InputError when the points are
/// degenerate (coincident, or the eyes in line with the chin-forehead axis).
ViewFrame faceFrame(const ft::Points& positions, const ft::Landmarks& landmarks);

/// An empty string when offscreen rendering can work here, else why not.
/// Debian's VTK renders through GLX even offscreen, and with no X server it
/// aborts the process, so this must be asked before the first render.
std::string offscreenUnavailableReason();

/// One picture: the mesh at `positions`, coloured by `errors` on `mask`.
struct HeatmapPicture {
  const ft::Mesh* mesh = nullptr;  ///< topology (polygons)
  ft::Points positions;            ///< where to draw the vertices
  std::vector<double> errors;      ///< one per vertex
  std::vector<char> mask;          ///< scored vertices (empty: all)
  double maxError = 1;             ///< top of the colour bar
  std::string title;               ///< first line, large ("jawOpen   E_rel 0.075")
  std::string subtitle;            ///< second line, small
  std::string barTitle;            ///< the colour bar's title
  ViewFrame view;
};

/// Renders pictures offscreen into PNGs. One window (one GL context) serves
/// every picture of a run. Construct only after offscreenUnavailableReason()
/// returned "".
class HeatmapRenderer {
public:
  /// Output size in pixels. The face fills the left kMeshViewportWidth of
  /// the image below a title band; the colour bar sits on the right.
  static constexpr int kWidth = 1024, kHeight = 1024;
  static constexpr double kMeshViewportWidth = 0.80, kMeshViewportHeight = 0.88;

  HeatmapRenderer();
  ~HeatmapRenderer();
  HeatmapRenderer(const HeatmapRenderer&) = delete;
  HeatmapRenderer& operator=(const HeatmapRenderer&) = delete;

  /// Writes `path` through a temporary file in the same folder and a rename,
  /// so a reader never sees half a PNG. Throws ft::InputError naming `path`.
  void writePng(const HeatmapPicture& picture, const std::string& path);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ftrender
