// One model in a VTK view: the surface (shaded, wireframe or with edges),
// optional per-vertex region colours, the 16 landmark glyphs with their
// labels, camera presets, and picking of the vertex under a click.
#pragma once
#include "facetransfer/mesh.h"
#include "project.h"

#include <QImage>
#include <QVTKOpenGLNativeWidget.h>
#include <vtkSmartPointer.h>
#include <vector>

class vtkActor;
class vtkBillboardTextActor3D;
class vtkScalarBarActor;
class vtkCellPicker;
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
  void render();

  /// The vertex nearest to the surface point under widget pixel `pos`, -1 if none.
  int pickVertex(const QPoint& pos);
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

protected:
  void mousePressEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;

private:
  void updateGlyphs();
  void updateNormals();
  void updateColors();

  const ft::Mesh* mesh_ = nullptr;
  ft::Triangulation tris_;
  std::vector<int> cellPolygon_;  // VTK cell -> mesh polygon
  ft::Points positions_;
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

  vtkSmartPointer<vtkRenderer> renderer_;
  vtkSmartPointer<vtkPolyData> poly_;
  vtkSmartPointer<vtkActor> surface_;
  vtkSmartPointer<vtkCellPicker> picker_;
  vtkSmartPointer<vtkTextActor> title_;
  vtkSmartPointer<vtkScalarBarActor> scalarBar_;
  std::vector<vtkSmartPointer<vtkSphereSource>> spheres_;
  std::vector<vtkSmartPointer<vtkActor>> glyphs_;
  std::vector<vtkSmartPointer<vtkBillboardTextActor3D>> labels_;
};

}  // namespace ftgui
