#include "heatmap.h"

#include "facetransfer/error.h"
#include "facetransfer/eval.h"
#include "facetransfer/io.h"

#include <X11/Xlib.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkLookupTable.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace ftrender {

namespace {

// Control points of the colour map. Saturated ends, so that "hot" (red)
// stays recognisable under shading and in a pixel test.
struct Stop {
  double t, r, g, b;
};
constexpr Stop kStops[] = {
    {0.00, 0.16, 0.28, 0.78},  // blue: no error
    {0.25, 0.12, 0.62, 0.86},  // cyan
    {0.50, 0.36, 0.78, 0.30},  // green
    {0.75, 0.98, 0.80, 0.16},  // yellow
    {1.00, 0.86, 0.08, 0.08},  // red: maxError and above
};

void mapColor(double t, double rgb[3]) {
  t = std::clamp(t, 0.0, 1.0);
  size_t k = 1;
  while (k + 1 < std::size(kStops) && kStops[k].t < t) ++k;
  const Stop &a = kStops[k - 1], &b = kStops[k];
  const double s = (t - a.t) / (b.t - a.t);
  rgb[0] = a.r + s * (b.r - a.r);
  rgb[1] = a.g + s * (b.g - a.g);
  rgb[2] = a.b + s * (b.b - a.b);
}

void styleText(vtkTextProperty* p, int size, bool bold) {
  p->SetFontFamilyToArial();
  p->SetFontSize(size);
  p->SetBold(bold);
  p->SetItalic(false);
  p->SetShadow(false);
  p->SetColor(0.95, 0.95, 0.95);
}

}  // namespace

vtkSmartPointer<vtkLookupTable> errorLookupTable(double maxError) {
  if (!(maxError > 0) || !std::isfinite(maxError)) maxError = 1;
  auto lut = vtkSmartPointer<vtkLookupTable>::New();
  const int n = 256;
  lut->SetNumberOfTableValues(n);
  lut->SetTableRange(0, maxError);
  for (int i = 0; i < n; ++i) {
    double rgb[3];
    mapColor(i / double(n - 1), rgb);
    lut->SetTableValue(i, rgb[0], rgb[1], rgb[2], 1.0);
  }
  lut->SetNanColor(kUnscoredGrey[0] / 255.0, kUnscoredGrey[1] / 255.0, kUnscoredGrey[2] / 255.0, 1.0);
  return lut;
}

vtkSmartPointer<vtkUnsignedCharArray> errorColors(const std::vector<double>& errors, const std::vector<char>& mask,
                                                  vtkLookupTable* lut) {
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetName("error_colors");
  colors->SetNumberOfComponents(3);
  colors->SetNumberOfTuples(vtkIdType(errors.size()));
  for (size_t i = 0; i < errors.size(); ++i) {
    unsigned char rgb[3] = {kUnscoredGrey[0], kUnscoredGrey[1], kUnscoredGrey[2]};
    if (mask.empty() || (i < mask.size() && mask[i])) {
      double c[3];
      lut->GetColor(errors[i], c);
      for (int k = 0; k < 3; ++k) rgb[k] = static_cast<unsigned char>(std::lround(255 * std::clamp(c[k], 0.0, 1.0)));
    }
    colors->SetTypedTuple(vtkIdType(i), rgb);
  }
  return colors;
}

vtkSmartPointer<vtkScalarBarActor> errorScalarBar(vtkLookupTable* lut, const std::string& title) {
  auto bar = vtkSmartPointer<vtkScalarBarActor>::New();
  bar->SetLookupTable(lut);
  bar->SetTitle(title.c_str());
  bar->SetNumberOfLabels(5);
  // Fixed decimals, three significant digits at the top: "0.351 0.263 ...
  // 0.088 0.000" rather than %g's ragged "0.351 ... 0.0877 0".
  const double top = lut->GetRange()[1];
  const int decimals = std::clamp(2 - int(std::floor(std::log10(top))), 0, 6);
  bar->SetLabelFormat(("%." + std::to_string(decimals) + "f").c_str());
  bar->SetOrientationToVertical();
  bar->SetTextPositionToPrecedeScalarBar();  // labels left of the bar: it hugs the window edge
  // A narrow bar in a wide actor: VTK draws the labels over the bar when
  // they do not fit beside it, white on yellow.
  bar->SetBarRatio(0.25);
  bar->UnconstrainedFontSizeOn();  // else VTK shrinks the labels to fit and they become unreadable
  styleText(bar->GetTitleTextProperty(), 16, true);
  styleText(bar->GetLabelTextProperty(), 14, false);
  bar->GetLabelTextProperty()->SetJustificationToRight();
  bar->GetLabelTextProperty()->SetVerticalJustificationToCentered();
  bar->GetPositionCoordinate()->SetCoordinateSystemToNormalizedViewport();
  bar->GetPositionCoordinate()->SetValue(0.76, 0.10);
  bar->SetWidth(0.22);
  bar->SetHeight(0.75);
  return bar;
}

std::string errorBarTitle(const std::string& units) {
  return "error (" + (units.empty() ? std::string("mesh units") : units) + ")";
}

double defaultErrorScale(const std::vector<double>& errors, const std::vector<double>& motion) {
  const double e = ft::percentile95(errors);
  if (e > 0) return e;
  const double m = ft::percentile95(motion);
  return m > 0 ? m : 1.0;
}

ViewFrame faceFrame(const ft::Points& x, const ft::Landmarks& l) {
  using namespace ft::lm;
  auto at = [&](int v) -> const ft::Vec3& {
    if (v < 0 || size_t(v) >= x.size()) throw ft::InputError("landmarks", "a point is not a vertex of the mesh");
    return x[size_t(v)];
  };
  const ft::Vec3 rightEye = 0.5 * (at(l.vertex[UpperRightEyelid]) + at(l.vertex[LowerRightEyelid]));
  const ft::Vec3 leftEye = 0.5 * (at(l.vertex[UpperLeftEyelid]) + at(l.vertex[LowerLeftEyelid]));
  const ft::Vec3 up = at(l.forehead) - at(l.chin);
  const ft::Vec3 across = leftEye - rightEye;
  // The subject's left x up points out of the face in a right-handed frame.
  const ft::Vec3 forward = across.cross(up);
  if (forward.norm() < 1e-9 * std::max(1.0, across.norm() * up.norm()) || up.norm() == 0)
    throw ft::InputError("landmarks", "the eyes, forehead and chin do not span a face plane");
  ViewFrame f;
  f.forward = forward.normalized();
  f.up = (up - up.dot(f.forward) * f.forward).normalized();
  return f;
}

std::string offscreenUnavailableReason() {
  const char* name = std::getenv("DISPLAY");
  if (!name || !*name) return "DISPLAY is not set";
  Display* d = XOpenDisplay(nullptr);
  if (!d) return std::string("cannot open the X display ") + name;
  int opcode = 0, event = 0, error = 0;
  const bool glx = XQueryExtension(d, "GLX", &opcode, &event, &error);
  XCloseDisplay(d);
  if (!glx) return std::string("the X display ") + name + " has no GLX";
  return {};
}

struct HeatmapRenderer::Impl {
  vtkSmartPointer<vtkRenderWindow> window;
  vtkSmartPointer<vtkRenderer> back, face;
  vtkSmartPointer<vtkPolyData> poly;
  vtkSmartPointer<vtkActor> surface;
  vtkSmartPointer<vtkTextActor> title, subtitle;
  vtkSmartPointer<vtkScalarBarActor> bar;
};

HeatmapRenderer::HeatmapRenderer() : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.window = vtkSmartPointer<vtkRenderWindow>::New();
  m.window->SetOffScreenRendering(1);
  m.window->SetSize(kWidth, kHeight);
  // The title and the bar live on a full-window layer underneath, the face
  // in its own viewport on top, so framing the face ignores the bar.
  m.window->SetNumberOfLayers(2);
  m.back = vtkSmartPointer<vtkRenderer>::New();
  m.back->SetLayer(0);
  m.back->SetBackground(0.11, 0.12, 0.14);
  m.face = vtkSmartPointer<vtkRenderer>::New();
  m.face->SetLayer(1);
  m.face->SetViewport(0, 0, kMeshViewportWidth, kMeshViewportHeight);
  m.face->InteractiveOff();
  m.window->AddRenderer(m.back);
  m.window->AddRenderer(m.face);

  m.poly = vtkSmartPointer<vtkPolyData>::New();
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(m.poly);
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarModeToUsePointData();
  mapper->ScalarVisibilityOn();
  m.surface = vtkSmartPointer<vtkActor>::New();
  m.surface->SetMapper(mapper);
  // Mostly ambient and diffuse with little specular, so a shaded colour
  // still reads as the colour bar's.
  m.surface->GetProperty()->SetAmbient(0.25);
  m.surface->GetProperty()->SetDiffuse(0.80);
  m.surface->GetProperty()->SetSpecular(0.05);
  m.face->AddActor(m.surface);

  m.title = vtkSmartPointer<vtkTextActor>::New();
  styleText(m.title->GetTextProperty(), 30, true);
  m.title->SetPosition(24, kHeight - 52);
  m.subtitle = vtkSmartPointer<vtkTextActor>::New();
  styleText(m.subtitle->GetTextProperty(), 17, false);
  m.subtitle->GetTextProperty()->SetColor(0.75, 0.76, 0.80);
  m.subtitle->SetPosition(24, kHeight - 82);
  m.back->AddActor2D(m.title);
  m.back->AddActor2D(m.subtitle);
}

HeatmapRenderer::~HeatmapRenderer() = default;

void HeatmapRenderer::writePng(const HeatmapPicture& p, const std::string& path) {
  if (!p.mesh || p.positions.size() != p.mesh->vertexCount() || p.errors.size() != p.positions.size())
    throw ft::InputError(path, "heatmap: positions and errors do not match the mesh");
  Impl& m = *impl_;

  const ft::Triangulation t = ft::triangulate(*p.mesh);
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetDataTypeToDouble();
  pts->SetNumberOfPoints(vtkIdType(p.positions.size()));
  for (size_t i = 0; i < p.positions.size(); ++i) pts->SetPoint(vtkIdType(i), p.positions[i].data());
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  for (const auto& tri : t.tris) {
    const vtkIdType ids[3] = {tri[0], tri[1], tri[2]};
    cells->InsertNextCell(3, ids);
  }
  const ft::Points n = ft::vertexNormals(p.positions, t.tris);
  auto normals = vtkSmartPointer<vtkDoubleArray>::New();
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(vtkIdType(n.size()));
  for (size_t i = 0; i < n.size(); ++i) normals->SetTuple(vtkIdType(i), n[i].data());
  auto lut = errorLookupTable(p.maxError);
  m.poly->Initialize();
  m.poly->SetPoints(pts);
  m.poly->SetPolys(cells);
  m.poly->GetPointData()->SetNormals(normals);
  m.poly->GetPointData()->SetScalars(errorColors(p.errors, p.mask, lut));
  m.poly->Modified();

  if (m.bar) m.back->RemoveActor2D(m.bar);
  m.bar = errorScalarBar(lut, p.barTitle);
  m.bar->GetPositionCoordinate()->SetValue(kMeshViewportWidth + 0.01, 0.08);
  m.bar->SetWidth(0.98 - kMeshViewportWidth);
  m.bar->SetHeight(kMeshViewportHeight - 0.14);
  styleText(m.bar->GetTitleTextProperty(), 22, true);
  styleText(m.bar->GetLabelTextProperty(), 20, false);
  m.back->AddActor2D(m.bar);
  m.title->SetInput(p.title.c_str());
  m.subtitle->SetInput(p.subtitle.c_str());

  // Parallel projection fitted to the face mask seen along -forward: the
  // same framing whatever the target's units, placement and rotation.
  const ft::Vec3 f = p.view.forward.normalized();
  const ft::Vec3 u = (p.view.up - p.view.up.dot(f) * f).normalized();
  const ft::Vec3 r = u.cross(f);  // the viewer's right (the subject's left)
  constexpr double inf = std::numeric_limits<double>::infinity();
  ft::Vec3 lo(inf, inf, inf), hi(-inf, -inf, -inf);
  bool any = false;
  for (int pass = 0; pass < 2 && !any; ++pass)  // the mask, or every vertex if it is empty
    for (size_t i = 0; i < p.positions.size(); ++i) {
      if (pass == 0 && !(i < p.mask.size() && p.mask[i])) continue;
      const ft::Vec3 q(p.positions[i].dot(r), p.positions[i].dot(u), p.positions[i].dot(f));
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
      any = true;
    }
  if (!any) throw ft::InputError(path, "heatmap: the mesh has no vertices");
  const ft::Vec3 mid = 0.5 * (lo + hi), ext = hi - lo;
  const ft::Vec3 centre = mid.x() * r + mid.y() * u + mid.z() * f;
  const double aspect = (kWidth * kMeshViewportWidth) / (kHeight * kMeshViewportHeight);
  const double halfH = std::max({0.5 * ext.y(), 0.5 * ext.x() / aspect, 1e-9});
  vtkCamera* cam = m.face->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(centre.data());
  const ft::Vec3 eye = centre + f * (2 * ext.norm() + 1e-9);
  cam->SetPosition(eye.data());
  cam->SetViewUp(u.data());
  cam->SetParallelScale(halfH * 1.08);
  m.face->ResetCameraClippingRange();

  m.window->Render();
  auto grab = vtkSmartPointer<vtkWindowToImageFilter>::New();
  grab->SetInput(m.window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->ShouldRerenderOff();
  grab->Update();
  auto png = vtkSmartPointer<vtkPNGWriter>::New();
  png->SetInputConnection(grab->GetOutputPort());
  png->WriteToMemoryOn();
  png->Write();
  vtkUnsignedCharArray* bytes = png->GetResult();
  if (!bytes || bytes->GetNumberOfValues() == 0) throw ft::InputError(path, "VTK produced no PNG data");
  // In memory first, then lib's writer: temporary file in the same folder,
  // fsync, rename.
  ft::writeFileAtomic(path, [&](std::ostream& o) {
    o.write(reinterpret_cast<const char*>(bytes->GetPointer(0)), std::streamsize(bytes->GetNumberOfValues()));
  });
}

}  // namespace ftrender
