// One model in a VTK view: the surface (shaded, wireframe or with edges),
// optional per-vertex region colours, the 16 landmark glyphs with their
// labels, camera presets, picking of the vertex under a click or under the
// hovering cursor, a highlight marker, and dragging of landmark glyphs.
#pragma once
#include "facetransfer/mesh.h"
#include "project.h"

#include <QImage>
#include <QTimer>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkSmartPointer.h>
#include <vector>

class vtkActor;
class vtkBillboardTextActor3D;
class vtkScalarBarActor;
class vtkCellPicker;
class vtkStaticCellLocator;
class vtkPolyData;
class vtkRenderer;
class vtkSphereSource;
class vtkTextActor;

namespace ftgui {

/// 14 well separated colours for the geodesic regions (METHOD.md §4.1).
QColor regionColor(int label);

class MeshView : public QVTKOpenGLNativeWidget {
  Q_OBJECT
public:
  enum class Display { Shaded, Wireframe, ShadedEdges };
  enum class Preset { Front, Side, Top };

  explicit MeshView(QWidget* parent = nullptr);
  ~MeshView() override;

  /// Shows `mesh` at its own positions (nullptr clears the view).
  void setMesh(const ft::Mesh* mesh);
  /// New positions for the same vertices (animation, pose preview).
  void setPositions(const ft::Points& positions);
  const ft::Points& positions() const { return positions_; }
  /// Glyphs for every placed point; `current` (-1: none) is highlighted.
  void setPoints(const PointArray& points, int current);
  /// Per-vertex region labels as colours; empty turns them off.
  void setRegions(const std::vector<int>& labels);
  /// Per-vertex errors as heatmap colours on `mask` (grey elsewhere), with
  /// a colour bar from 0 to `maxError`; it covers the regions while on.
  /// The errors are kept as the point-data array "error".
  void setErrorHeatmap(const std::vector<double>& errors, const std::vector<char>& mask, double maxError,
                       const QString& barTitle);
  void clearErrorHeatmap();
  bool showsErrorHeatmap() const { return !heatErrors_.empty(); }
  /// The surface as drawn (points, triangles, normals, colour arrays).
  vtkPolyData* polyData() const;
  void setDisplay(Display d);
  void setPreset(Preset p);
  void frameAll();
  void setTitle(const QString& title);
  /// Renders now.
  void render();
  /// Renders on a later pass of the event loop; any number of requests
  /// before that cost one render. The views waiting are drawn one per pass,
  /// so the UI answers between two views' renders.
  void requestRender();
  bool renderPending() const { return renderPending_; }
  /// True when OpenGL is a software rasterizer (llvmpipe, softpipe, swrast).
  /// The views then render without multisampling (it made llvmpipe's
  /// renders two to three times slower); FACETRANSFER_MSAA=N overrides.
  static bool softwareOpenGL();

  /// The vertex nearest to the surface point under widget pixel `pos`, -1 if none.
  int pickVertex(const QPoint& pos);
  /// Where world point `x` appears, in widget pixels.
  QPointF projectToWidget(const ft::Vec3& x) const;

  // === Hover and highlight
  /// A marker on `vertex` that follows the shown positions (-1 hides it).
  /// Call render() afterwards; nothing is drawn here.
  void setHighlight(int vertex);
  int highlight() const { return highlight_; }
  /// When on, moving the mouse with no button held emits vertexHovered for
  /// the vertex under the cursor: one pick per kHoverIntervalMs at most,
  /// and only when the vertex changes.
  void setHoverEnabled(bool on);
  int hoveredVertex() const { return hovered_; }
  static constexpr int kHoverIntervalMs = 15;

  // === Dragging landmarks
  /// When on, a press on a visible landmark glyph grabs it instead of
  /// turning the camera; it follows the surface (snapping to vertices) and
  /// the release emits landmarkDragged once.
  void setLandmarkDragEnabled(bool on) { dragEnabled_ = on; }
  /// The placed point whose glyph is visible under widget pixel `pos`, -1 if none.
  int glyphAt(const QPoint& pos);
  /// The point being dragged, -1 when no drag is under way.
  int draggedPoint() const { return dragPoint_; }
  /// Takes over `other`'s camera relative to each model's centre and size,
  /// so the two faces stay framed alike although their units differ.
  void followCamera(const MeshView& other);
  /// The current rendering as an image (vtkWindowToImageFilter).
  QImage renderImage();
  vtkRenderer* renderer() const;
  bool hasMesh() const { return mesh_ != nullptr; }

signals:
  /// A click (press and release without a drag) on the surface.
  void vertexPicked(int vertex);
  /// The user moved the camera (or a preset / frame-all was applied).
  void cameraMoved();
  /// The vertex under the hovering cursor changed (-1: off the surface).
  void vertexHovered(int vertex);
  /// A landmark glyph was dragged from its vertex to `vertex` and released.
  void landmarkDragged(int point, int vertex);

protected:
  bool event(QEvent* e) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void leaveEvent(QEvent* e) override;
  void initializeGL() override;

private:
  void warmUp();
  void updateGlyphs();
  void updateHighlight();
  void updateNormals();
  void updateColors();
  void hoverNow();
  void dragMove(const QPoint& pos);
  void dragRelease(const QPoint& pos);

  const ft::Mesh* mesh_ = nullptr;
  ft::Triangulation tris_;
  std::vector<int> cellPolygon_;  // VTK cell -> mesh polygon
  ft::Points positions_;
  ft::Points normals_;  // of positions_
  PointArray points_;
  int current_ = -1;
  ft::Vec3 center_ = ft::Vec3::Zero();
  double size_ = 1;
  std::vector<int> regionLabels_;
  std::vector<double> heatErrors_;
  std::vector<char> heatMask_;
  double heatMax_ = 1;
  QString heatTitle_;
  QPoint pressPos_;
  bool pressed_ = false;
  bool renderPending_ = false;
  int highlight_ = -1;
  bool hoverEnabled_ = false;
  int hovered_ = -1;
  QPoint hoverPos_;
  QTimer hoverTimer_;
  bool dragEnabled_ = false;
  int dragPoint_ = -1;      // the grabbed point
  int dragFrom_ = -1;       // its vertex when grabbed
  bool dragMoved_ = false;  // past the click tolerance

  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkPolyData> poly_;
  vtkSmartPointer<vtkActor> surface_;
  vtkSmartPointer<vtkCellPicker> picker_;
  vtkSmartPointer<vtkStaticCellLocator> locator_;  // rebuilt lazily after the positions change
  vtkSmartPointer<vtkSphereSource> highlightSphere_;
  vtkSmartPointer<vtkActor> highlightActor_;
  vtkSmartPointer<vtkTextActor> title_;
  vtkSmartPointer<vtkScalarBarActor> scalarBar_;
  std::vector<vtkSmartPointer<vtkSphereSource>> spheres_;
  std::vector<vtkSmartPointer<vtkActor>> glyphs_;
  std::vector<vtkSmartPointer<vtkBillboardTextActor3D>> labels_;
};

}  // namespace ftgui
