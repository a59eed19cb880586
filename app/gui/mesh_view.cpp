#include "mesh_view.h"

#include "heatmap.h"

#include <QCoreApplication>
#include <QLineF>
#include <QMouseEvent>
#include <QOffscreenSurface>
#include <QOpenGLContext>
#include <QOpenGLFunctions>
#include <QPointer>
#include <QTimer>
#include <vtkActor.h>
#include <vtkBillboardTextActor3D.h>
#include <vtkCallbackCommand.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellPicker.h>
#include <vtkDoubleArray.h>
#include <vtkFloatArray.h>
#include <vtkGenericOpenGLRenderWindow.h>
#include <vtkImageData.h>
#include <vtkInteractorStyleTrackballCamera.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkProperty.h>
#include <vtkRenderWindowInteractor.h>
#include <vtkRenderer.h>
#include <vtkScalarBarActor.h>
#include <vtkLookupTable.h>
#include <vtkSphereSource.h>
#include <vtkStaticCellLocator.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <deque>

namespace ftgui {

QColor regionColor(int label) {
  // Hand-picked so neighbouring regions (brows, lids, cheeks, lips) differ.
  static const QColor kColors[ft::kLandmarkCount] = {
      QColor(230, 25, 75),   QColor(60, 180, 75),  QColor(255, 225, 25), QColor(0, 130, 200),
      QColor(245, 130, 48),  QColor(145, 30, 180), QColor(70, 240, 240), QColor(240, 50, 230),
      QColor(210, 245, 60),  QColor(250, 190, 212), QColor(0, 128, 128), QColor(170, 110, 40),
      QColor(128, 0, 0),     QColor(0, 0, 128)};
  if (label < 0) return QColor(120, 120, 120);
  return kColors[label % ft::kLandmarkCount];
}

MeshView::MeshView(QWidget* parent) : QVTKOpenGLNativeWidget(parent) {
  points_.fill(-1);
  setMouseTracking(true);  // moves without a button held, for the hover highlight
  auto window = vtkSmartPointer<vtkGenericOpenGLRenderWindow>::New();
  if (qEnvironmentVariableIsSet("FACETRANSFER_MSAA"))
    window->SetMultiSamples(std::max(0, qEnvironmentVariableIntValue("FACETRANSFER_MSAA")));
  else if (softwareOpenGL())
    window->SetMultiSamples(0);
  setRenderWindow(window);
  renderer_ = vtkSmartPointer<vtkRenderer>::New();
  renderer_->GradientBackgroundOn();
  renderer_->SetBackground(0.16, 0.17, 0.20);
  renderer_->SetBackground2(0.36, 0.38, 0.43);
  window->AddRenderer(renderer_);

  auto style = vtkSmartPointer<vtkInteractorStyleTrackballCamera>::New();
  window->GetInteractor()->SetInteractorStyle(style);
  auto cb = vtkSmartPointer<vtkCallbackCommand>::New();
  cb->SetClientData(this);
  cb->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
    emit static_cast<MeshView*>(self)->cameraMoved();
  });
  style->AddObserver(vtkCommand::InteractionEvent, cb);
  style->AddObserver(vtkCommand::EndInteractionEvent, cb);

  poly_ = vtkSmartPointer<vtkPolyData>::New();
  auto mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  mapper->SetInputData(poly_);
  mapper->ScalarVisibilityOff();
  mapper->SetColorModeToDirectScalars();
  mapper->SetScalarModeToUsePointData();
  surface_ = vtkSmartPointer<vtkActor>::New();
  surface_->SetMapper(mapper);
  auto* prop = surface_->GetProperty();
  prop->SetColor(0.86, 0.78, 0.72);
  prop->SetSpecular(0.15);
  prop->SetSpecularPower(20);
  prop->SetEdgeColor(0.25, 0.25, 0.3);
  surface_->VisibilityOff();
  renderer_->AddActor(surface_);

  picker_ = vtkSmartPointer<vtkCellPicker>::New();
  picker_->SetTolerance(0.0005);
  picker_->PickFromListOn();
  picker_->AddPickList(surface_);
  // Hovering picks on every mouse move: a cell locator makes that a tree
  // walk instead of a test of every triangle.
  locator_ = vtkSmartPointer<vtkStaticCellLocator>::New();
  locator_->SetDataSet(poly_);
  picker_->AddLocator(locator_);

  highlightSphere_ = vtkSmartPointer<vtkSphereSource>::New();
  highlightSphere_->SetThetaResolution(16);
  highlightSphere_->SetPhiResolution(12);
  auto hm = vtkSmartPointer<vtkPolyDataMapper>::New();
  hm->SetInputConnection(highlightSphere_->GetOutputPort());
  highlightActor_ = vtkSmartPointer<vtkActor>::New();
  highlightActor_->SetMapper(hm);
  highlightActor_->GetProperty()->SetColor(0.1, 0.95, 0.95);
  highlightActor_->GetProperty()->SetAmbient(0.4);
  highlightActor_->PickableOff();
  highlightActor_->VisibilityOff();
  renderer_->AddActor(highlightActor_);
  hoverTimer_.setSingleShot(true);
  hoverTimer_.setInterval(kHoverIntervalMs);
  connect(&hoverTimer_, &QTimer::timeout, this, &MeshView::hoverNow);

  title_ = vtkSmartPointer<vtkTextActor>::New();
  title_->GetTextProperty()->SetFontSize(16);
  title_->GetTextProperty()->SetColor(0.95, 0.95, 0.95);
  title_->SetPosition(10, 10);
  renderer_->AddActor2D(title_);

  for (int p = 0; p < kPointCount; ++p) {
    auto s = vtkSmartPointer<vtkSphereSource>::New();
    s->SetThetaResolution(16);
    s->SetPhiResolution(12);
    auto m = vtkSmartPointer<vtkPolyDataMapper>::New();
    m->SetInputConnection(s->GetOutputPort());
    auto a = vtkSmartPointer<vtkActor>::New();
    a->SetMapper(m);
    a->PickableOff();
    a->VisibilityOff();
    renderer_->AddActor(a);
    auto t = vtkSmartPointer<vtkBillboardTextActor3D>::New();
    t->SetInput(pointLabel(p).toUtf8().constData());
    t->GetTextProperty()->SetFontSize(15);
    t->GetTextProperty()->BoldOn();
    t->GetTextProperty()->SetColor(1, 1, 1);
    t->GetTextProperty()->SetBackgroundColor(0.1, 0.1, 0.1);
    t->GetTextProperty()->SetBackgroundOpacity(0.6);
    t->PickableOff();
    t->VisibilityOff();
    renderer_->AddActor(t);
    spheres_.push_back(s);
    glyphs_.push_back(a);
    labels_.push_back(t);
  }
}

MeshView::~MeshView() = default;

vtkRenderer* MeshView::renderer() const { return renderer_; }

namespace {

vtkSmartPointer<vtkFloatArray> floatTuples(const ft::Points& v) {
  auto a = vtkSmartPointer<vtkFloatArray>::New();
  a->SetNumberOfComponents(3);
  a->SetNumberOfTuples(vtkIdType(v.size()));
  float* out = a->GetPointer(0);
  for (const auto& x : v) {
    *out++ = float(x.x());
    *out++ = float(x.y());
    *out++ = float(x.z());
  }
  return a;
}

}  // namespace

void MeshView::setMesh(const ft::Mesh* mesh) {
  mesh_ = mesh;
  points_.fill(-1);
  // Colours belong to the old mesh, even when the vertex count happens to match.
  regionLabels_.clear();
  heatErrors_.clear();
  heatMask_.clear();
  highlight_ = -1;
  hovered_ = -1;
  dragPoint_ = -1;
  if (scalarBar_) scalarBar_->VisibilityOff();
  if (!mesh) {
    poly_->Initialize();
    positions_.clear();
    surface_->VisibilityOff();
    updateColors();
    updateGlyphs();
    updateHighlight();
    render();
    return;
  }
  tris_ = ft::triangulate(*mesh);
  // Triangles rather than the user's polygons: VTK shades non-planar quads
  // badly, and the picker's cell maps back to a polygon either way.
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cellPolygon_.clear();
  for (size_t i = 0; i < tris_.tris.size(); ++i) {
    const auto& t = tris_.tris[i];
    const vtkIdType ids[3] = {t[0], t[1], t[2]};
    cells->InsertNextCell(3, ids);
    cellPolygon_.push_back(tris_.polygonOf[i]);
  }
  poly_->Initialize();
  poly_->SetPolys(cells);
  positions_.clear();
  setPositions(mesh->positions);
  updateColors();
  ft::Vec3 lo = mesh->positions.empty() ? ft::Vec3::Zero() : mesh->positions[0], hi = lo;
  for (const auto& p : mesh->positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  center_ = 0.5 * (lo + hi);
  size_ = std::max((hi - lo).norm(), 1e-9);
  for (auto& s : spheres_) s->SetRadius(size_ * 0.006);
  highlightSphere_->SetRadius(size_ * 0.008);
  updateHighlight();
  surface_->VisibilityOn();
  setPreset(Preset::Front);
}

void MeshView::setPositions(const ft::Points& positions) {
  if (!mesh_ || positions.size() != mesh_->vertexCount()) return;
  positions_ = positions;
  // Single precision, as the GPU draws them: filled in one pass, which made
  // building the 50k-vertex view 5-6 ms instead of 8-12 (its render measured
  // the same either way).
  auto pts = vtkSmartPointer<vtkPoints>::New();
  pts->SetData(floatTuples(positions));
  poly_->SetPoints(pts);
  updateNormals();
  poly_->Modified();  // also tells the cell locator to rebuild before the next pick
  updateGlyphs();
  updateHighlight();
}

void MeshView::updateNormals() {
  normals_ = ft::vertexNormals(positions_, tris_.tris);
  poly_->GetPointData()->SetNormals(floatTuples(normals_));
}

void MeshView::setPoints(const PointArray& points, int current) {
  points_ = points;
  current_ = current;
  updateGlyphs();
}

void MeshView::updateGlyphs() {
  const ft::Points& normals = normals_;
  for (int p = 0; p < kPointCount; ++p) {
    const int v = points_[p];
    const bool on = mesh_ && v >= 0 && size_t(v) < positions_.size();
    glyphs_[p]->SetVisibility(on);
    labels_[p]->SetVisibility(on);
    if (!on) continue;
    const ft::Vec3& x = positions_[v];
    spheres_[p]->SetCenter(x.data());
    // Scale points blue, landmarks red, the one being placed yellow and larger.
    auto* prop = glyphs_[p]->GetProperty();
    if (p == current_) prop->SetColor(1.0, 0.85, 0.1);
    else if (p < 2) prop->SetColor(0.2, 0.5, 1.0);
    else prop->SetColor(0.95, 0.15, 0.15);
    spheres_[p]->SetRadius(size_ * (p == current_ ? 0.009 : 0.006));
    // The label sits just off the surface so the face does not hide it.
    ft::Vec3 at = x + normals[v].normalized() * size_ * 0.03;
    labels_[p]->SetPosition(at.data());
    // Lid labels above/below their lid and scale-point labels to the left,
    // so close pairs (5/6, 7/8, 14/C) stay readable.
    const bool upperLid = p == 2 + ft::lm::UpperRightEyelid || p == 2 + ft::lm::UpperLeftEyelid;
    const bool lowerLid = p == 2 + ft::lm::LowerRightEyelid || p == 2 + ft::lm::LowerLeftEyelid;
    labels_[p]->SetDisplayOffset(p < 2 ? -22 : 7, upperLid ? 12 : lowerLid ? -22 : 5);
  }
}

void MeshView::setHighlight(int vertex) {
  if (vertex == highlight_) return;
  highlight_ = vertex;
  updateHighlight();
}

void MeshView::updateHighlight() {
  const bool on = mesh_ && highlight_ >= 0 && size_t(highlight_) < positions_.size();
  highlightActor_->SetVisibility(on);
  if (on) highlightSphere_->SetCenter(positions_[size_t(highlight_)].data());
}

void MeshView::setRegions(const std::vector<int>& labels) {
  regionLabels_ = labels;
  updateColors();
}

void MeshView::setErrorHeatmap(const std::vector<double>& errors, const std::vector<char>& mask, double maxError,
                               const QString& barTitle) {
  heatErrors_ = errors;
  heatMask_ = mask;
  // A new bar only when its scale or title changes, not on every step of
  // the weight slider.
  if (!scalarBar_ || maxError != heatMax_ || barTitle != heatTitle_) {
    if (scalarBar_) renderer_->RemoveActor2D(scalarBar_);
    scalarBar_ = ftrender::errorScalarBar(ftrender::errorLookupTable(maxError), barTitle.toStdString());
    renderer_->AddActor2D(scalarBar_);
    heatMax_ = maxError;
    heatTitle_ = barTitle;
  }
  updateColors();
}

void MeshView::clearErrorHeatmap() {
  heatErrors_.clear();
  heatMask_.clear();
  updateColors();
}

vtkPolyData* MeshView::polyData() const { return poly_; }

void MeshView::updateColors() {
  // One set of colours at a time: the heatmap, else the regions, else none.
  auto* mapper = surface_->GetMapper();
  auto* pd = poly_->GetPointData();
  pd->RemoveArray("error");
  const size_t n = mesh_ ? mesh_->vertexCount() : 0;
  const bool heat = n && heatErrors_.size() == n;
  if (scalarBar_) scalarBar_->SetVisibility(heat);
  if (heat) {
    auto* lut = vtkLookupTable::SafeDownCast(scalarBar_->GetLookupTable());
    pd->SetScalars(ftrender::errorColors(heatErrors_, heatMask_, lut));
    auto err = vtkSmartPointer<vtkDoubleArray>::New();
    err->SetName("error");
    err->SetNumberOfValues(vtkIdType(n));
    for (size_t i = 0; i < n; ++i) err->SetValue(vtkIdType(i), heatErrors_[i]);
    pd->AddArray(err);
    mapper->ScalarVisibilityOn();
    return;
  }
  if (!n || regionLabels_.size() != n) {
    pd->SetScalars(nullptr);
    mapper->ScalarVisibilityOff();
    return;
  }
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetName("regions");
  colors->SetNumberOfComponents(3);
  colors->SetNumberOfTuples(vtkIdType(n));
  for (size_t i = 0; i < n; ++i) {
    const QColor c = regionColor(regionLabels_[i]);
    const unsigned char rgb[3] = {uchar(c.red()), uchar(c.green()), uchar(c.blue())};
    colors->SetTypedTuple(vtkIdType(i), rgb);
  }
  pd->SetScalars(colors);
  mapper->ScalarVisibilityOn();
}

void MeshView::setDisplay(Display d) {
  auto* prop = surface_->GetProperty();
  if (d == Display::Wireframe) {
    prop->SetRepresentationToWireframe();
    prop->EdgeVisibilityOff();
  } else {
    prop->SetRepresentationToSurface();
    prop->SetEdgeVisibility(d == Display::ShadedEdges);
  }
}

void MeshView::setPreset(Preset p) {
  vtkCamera* cam = renderer_->GetActiveCamera();
  // Faces are modelled looking down +z with +y up (ICT, glTF convention).
  ft::Vec3 dir = ft::Vec3::UnitZ(), up = ft::Vec3::UnitY();
  if (p == Preset::Side) dir = -ft::Vec3::UnitX();  // the subject's right profile
  if (p == Preset::Top) dir = ft::Vec3::UnitY(), up = -ft::Vec3::UnitZ();
  cam->SetFocalPoint(center_.data());
  const ft::Vec3 pos = center_ + dir * size_ * 2.0;
  cam->SetPosition(pos.data());
  cam->SetViewUp(up.data());
  cam->SetViewAngle(30);
  frameAll();
}

void MeshView::frameAll() {
  if (mesh_) renderer_->ResetCamera();
  renderer_->ResetCameraClippingRange();
  emit cameraMoved();
}

void MeshView::setTitle(const QString& title) { title_->SetInput(title.toUtf8().constData()); }

void MeshView::render() {
  renderPending_ = false;
  if (renderWindow()) renderWindow()->Render();
}

namespace {

// The views waiting for a deferred render, served one per pass of the event
// loop. Under software OpenGL a render of a 50k-vertex view takes tens of
// ms; served one at a time, the input and timers that came in meanwhile get
// in between two views' renders instead of waiting for both. A single-shot
// QTimer started anew after each render, so it falls due after the timers
// that fell due during that render. (QTimer::singleShot(0) would not do: Qt
// 5.15 makes it a posted event, and posted events run back to back; nor would
// a repeating zero timer, which Qt reschedules from the start of the pass.)
struct RenderQueue {
  std::deque<QPointer<MeshView>> views;
  QPointer<QTimer> timer;  // owned by the application, made anew with it

  static RenderQueue& instance() {
    static RenderQueue q;
    if (!q.timer) {
      q.timer = new QTimer(QCoreApplication::instance());
      q.timer->setSingleShot(true);
      q.timer->setInterval(0);
      QObject::connect(q.timer, &QTimer::timeout, [] { instance().serveOne(); });
    }
    return q;
  }
  void add(MeshView* v) {
    views.emplace_back(v);
    if (!timer->isActive()) timer->start();
  }
  void serveOne() {
    while (!views.empty()) {
      QPointer<MeshView> v = views.front();
      views.pop_front();
      if (v && v->renderPending()) {
        v->render();
        break;
      }
    }
    if (!views.empty()) timer->start();
  }
};

}  // namespace

void MeshView::initializeGL() {
  QVTKOpenGLNativeWidget::initializeGL();
  QTimer::singleShot(0, this, &MeshView::warmUp);
}

void MeshView::warmUp() {
  // The first render of each kind of actor compiles its shaders and, under
  // software OpenGL, that costs more than drawing a 50k-vertex face: done
  // here, at start-up, on a tetrahedron standing in for the face (plain and
  // coloured, with a glyph, a label and the highlight), so that opening a
  // project costs only the drawing. A face that came first needs none.
  if (mesh_ || !renderWindow()) return;
  auto pts = vtkSmartPointer<vtkPoints>::New();
  double corners[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  auto normals = vtkSmartPointer<vtkFloatArray>::New();
  normals->SetNumberOfComponents(3);
  auto colors = vtkSmartPointer<vtkUnsignedCharArray>::New();
  colors->SetNumberOfComponents(3);
  for (const auto& c : corners) {
    pts->InsertNextPoint(c);
    normals->InsertNextTuple3(c[0] - 0.25, c[1] - 0.25, c[2] - 0.25);
    colors->InsertNextTuple3(200, 120, 60);
  }
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  const vtkIdType tris[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  for (const auto& t : tris) cells->InsertNextCell(3, t);
  poly_->SetPoints(pts);
  poly_->SetPolys(cells);
  poly_->GetPointData()->SetNormals(normals);

  auto camera = vtkSmartPointer<vtkCamera>::New();
  camera->DeepCopy(renderer_->GetActiveCamera());
  surface_->VisibilityOn();
  spheres_[0]->SetCenter(corners[1]);
  spheres_[0]->SetRadius(0.05);
  glyphs_[0]->VisibilityOn();
  labels_[0]->SetPosition(corners[1]);
  labels_[0]->VisibilityOn();
  highlightSphere_->SetCenter(corners[2]);
  highlightActor_->VisibilityOn();
  renderer_->ResetCamera();  // off-screen actors would be culled, not drawn
  render();
  poly_->GetPointData()->SetScalars(colors);
  surface_->GetMapper()->ScalarVisibilityOn();
  render();

  renderer_->GetActiveCamera()->DeepCopy(camera);
  setMesh(nullptr);  // back to the empty view, drawn
}

void MeshView::requestRender() {
  if (renderPending_) return;
  renderPending_ = true;
  RenderQueue::instance().add(this);
}

bool MeshView::softwareOpenGL() {
  // Asked once, of a context of the app's default format, before any view
  // creates its own.
  static const bool software = [] {
    QOffscreenSurface surface;
    surface.create();
    QOpenGLContext context;
    if (!context.create() || !context.makeCurrent(&surface)) return false;
    const auto* r = reinterpret_cast<const char*>(context.functions()->glGetString(GL_RENDERER));
    const QString renderer = QString::fromLatin1(r ? r : "").toLower();
    context.doneCurrent();
    return renderer.contains(QLatin1String("llvmpipe")) || renderer.contains(QLatin1String("softpipe")) ||
           renderer.contains(QLatin1String("swrast")) || renderer.contains(QLatin1String("software"));
  }();
  return software;
}

void MeshView::followCamera(const MeshView& other) {
  vtkCamera* src = other.renderer_->GetActiveCamera();
  vtkCamera* dst = renderer_->GetActiveCamera();
  const double s = size_ / other.size_;
  ft::Vec3 f, p;
  src->GetFocalPoint(f.data());
  src->GetPosition(p.data());
  const ft::Vec3 nf = center_ + (f - other.center_) * s, np = center_ + (p - other.center_) * s;
  dst->SetFocalPoint(nf.data());
  dst->SetPosition(np.data());
  dst->SetViewUp(src->GetViewUp());
  dst->SetViewAngle(src->GetViewAngle());
  renderer_->ResetCameraClippingRange();
}

int MeshView::pickVertex(const QPoint& pos) {
  if (!mesh_) return -1;
  const double dpr = devicePixelRatioF();
  const double x = pos.x() * dpr, y = (height() - 1 - pos.y()) * dpr;
  // A no-op unless the positions changed since the last build.
  locator_->BuildLocator();
  if (!picker_->Pick(x, y, 0, renderer_)) return -1;
  const vtkIdType cell = picker_->GetCellId();
  if (cell < 0 || size_t(cell) >= cellPolygon_.size()) return -1;
  ft::Vec3 hit;
  picker_->GetPickPosition(hit.data());
  // METHOD.md §1: landmarks are vertices, so take the picked polygon's
  // corner nearest to the hit point.
  const int poly = cellPolygon_[size_t(cell)];
  int best = -1;
  double bestD = 0;
  for (int c = mesh_->polyStart[poly]; c < mesh_->polyStart[poly + 1]; ++c) {
    const int v = mesh_->polyVerts[c];
    const double d = (positions_[v] - hit).squaredNorm();
    if (best < 0 || d < bestD) best = v, bestD = d;
  }
  return best;
}

QImage MeshView::renderImage() {
  render();
  auto w2i = vtkSmartPointer<vtkWindowToImageFilter>::New();
  w2i->SetInput(renderWindow());
  w2i->SetInputBufferTypeToRGB();
  w2i->ReadFrontBufferOff();
  w2i->ShouldRerenderOn();
  w2i->Update();
  vtkImageData* img = w2i->GetOutput();
  int dims[3];
  img->GetDimensions(dims);
  QImage out(dims[0], dims[1], QImage::Format_RGB888);
  const auto* src = static_cast<const unsigned char*>(img->GetScalarPointer());
  // VTK rows go bottom-up.
  for (int y = 0; y < dims[1]; ++y)
    memcpy(out.scanLine(dims[1] - 1 - y), src + size_t(y) * dims[0] * 3, size_t(dims[0]) * 3);
  return out;
}

QPointF MeshView::projectToWidget(const ft::Vec3& x) const {
  renderer_->SetWorldPoint(x.x(), x.y(), x.z(), 1.0);
  renderer_->WorldToDisplay();
  double d[3];
  renderer_->GetDisplayPoint(d);
  const double dpr = devicePixelRatioF();
  return {d[0] / dpr, height() - 1 - d[1] / dpr};
}

int MeshView::glyphAt(const QPoint& pos) {
  if (!mesh_) return -1;
  vtkCamera* cam = renderer_->GetActiveCamera();
  ft::Vec3 eye;
  cam->GetPosition(eye.data());
  // Within a few pixels of the glyph's centre (or its drawn radius, when
  // zoomed in), nearest first.
  int best = -1;
  double bestD = 0;
  for (int p = 0; p < kPointCount; ++p) {
    const int v = points_[p];
    if (v < 0 || size_t(v) >= positions_.size()) continue;
    const ft::Vec3& x = positions_[size_t(v)];
    const QPointF c = projectToWidget(x);
    const ft::Vec3 side = x + ft::Vec3(cam->GetViewUp()).normalized() * spheres_[p]->GetRadius();
    const double r = std::max(8.0, QLineF(c, projectToWidget(side)).length() + 2);
    const double d = QLineF(c, QPointF(pos)).length();
    if (d > r || (best >= 0 && d >= bestD)) continue;
    best = p;
    bestD = d;
  }
  if (best < 0) return -1;
  // A glyph behind the face (seen through it) is not grabbed: the surface
  // under the cursor must not be clearly nearer than the glyph.
  const double dpr = devicePixelRatioF();
  locator_->BuildLocator();
  if (picker_->Pick(pos.x() * dpr, (height() - 1 - pos.y()) * dpr, 0, renderer_)) {
    ft::Vec3 hit;
    picker_->GetPickPosition(hit.data());
    const ft::Vec3& x = positions_[size_t(points_[best])];
    if ((hit - eye).norm() < (x - eye).norm() - 3 * spheres_[best]->GetRadius()) return -1;
  }
  return best;
}

void MeshView::setHoverEnabled(bool on) {
  hoverEnabled_ = on;
  if (!on) {
    hoverTimer_.stop();
    hovered_ = -1;
  }
}

void MeshView::hoverNow() {
  if (!hoverEnabled_) return;
  const int v = pickVertex(hoverPos_);
  if (v == hovered_) return;
  hovered_ = v;
  emit vertexHovered(v);
}

bool MeshView::event(QEvent* e) {
  // QVTKOpenGLNativeWidget::event hands every mouse event to VTK's
  // interactor before Qt's handlers run: a glyph drag must stop here, or
  // the camera would turn under it.
  if (e->type() == QEvent::MouseButtonPress) {
    auto* me = static_cast<QMouseEvent*>(e);
    const int p = me->button() == Qt::LeftButton && dragEnabled_ ? glyphAt(me->pos()) : -1;
    if (p >= 0) {
      hoverTimer_.stop();
      pressPos_ = me->pos();
      dragPoint_ = p;
      dragFrom_ = points_[p];
      dragMoved_ = false;
      me->accept();
      return true;
    }
  } else if (dragPoint_ >= 0 && (e->type() == QEvent::MouseMove || e->type() == QEvent::MouseButtonRelease ||
                                 e->type() == QEvent::MouseButtonDblClick)) {
    auto* me = static_cast<QMouseEvent*>(e);
    if (e->type() == QEvent::MouseMove) dragMove(me->pos());
    else if (e->type() == QEvent::MouseButtonRelease && me->button() == Qt::LeftButton) dragRelease(me->pos());
    me->accept();
    return true;
  }
  return QVTKOpenGLNativeWidget::event(e);
}

void MeshView::dragMove(const QPoint& pos) {
  if (!dragMoved_ && (pos - pressPos_).manhattanLength() <= 3) return;
  dragMoved_ = true;
  // METHOD.md §1: a landmark is a vertex, so the glyph snaps to the vertex
  // under the cursor, and off the surface it stays where it was.
  const int v = pickVertex(pos);
  if (v >= 0 && v != points_[dragPoint_]) {
    points_[dragPoint_] = v;
    updateGlyphs();
    render();
  }
}

void MeshView::dragRelease(const QPoint& pos) {
  const int p = dragPoint_, to = points_[p];
  const bool moved = dragMoved_;
  dragPoint_ = -1;
  // The document decides: the glyph goes back until the edit comes in
  // through the project, as one undoable command.
  points_[p] = dragFrom_;
  updateGlyphs();
  if (moved && to != dragFrom_) {
    emit landmarkDragged(p, to);
  } else if (!moved) {
    const int v = pickVertex(pos);  // a click on a glyph is still a click
    if (v >= 0) emit vertexPicked(v);
  }
  render();
}

void MeshView::mousePressEvent(QMouseEvent* e) {
  if (e->button() == Qt::LeftButton) {
    pressPos_ = e->pos();
    pressed_ = true;
    hoverTimer_.stop();
  }
  QVTKOpenGLNativeWidget::mousePressEvent(e);
}

void MeshView::mouseMoveEvent(QMouseEvent* e) {
  if (hoverEnabled_ && e->buttons() == Qt::NoButton) {
    hoverPos_ = e->pos();
    if (!hoverTimer_.isActive()) hoverTimer_.start();
  }
  QVTKOpenGLNativeWidget::mouseMoveEvent(e);
}

void MeshView::mouseReleaseEvent(QMouseEvent* e) {
  QVTKOpenGLNativeWidget::mouseReleaseEvent(e);
  if (e->button() != Qt::LeftButton || !pressed_) return;
  pressed_ = false;
  if ((e->pos() - pressPos_).manhattanLength() > 3) return;  // a drag turned the camera
  const int v = pickVertex(e->pos());
  if (v >= 0) emit vertexPicked(v);
}

void MeshView::leaveEvent(QEvent* e) {
  hoverTimer_.stop();
  if (hoverEnabled_ && hovered_ != -1) {
    hovered_ = -1;
    emit vertexHovered(-1);
  }
  QVTKOpenGLNativeWidget::leaveEvent(e);
}

}  // namespace ftgui
