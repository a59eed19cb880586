// METHOD.md §5 pose-to-pose animation: clips painted on tracks over a time
// ruler. Drag a clip to move it, its edges to resize it, the ruler to scrub.
// Overlapping clips are allowed (their weights add) and get their own lanes.
// An animation clip (a whole base animation) shows its curves and key ticks;
// dragging its front edge trims it rather than stretching it.
#pragma once
#include "project.h"

#include <QWidget>

class QPainter;

namespace ftgui {

class TimelineWidget : public QWidget {
  Q_OBJECT
public:
  explicit TimelineWidget(Project* project, QWidget* parent = nullptr);

  double time() const { return time_; }
  void setTime(double t);
  int selected() const { return selected_; }
  void setSelected(int clip);
  double pixelsPerSecond() const { return pps_; }
  void setPixelsPerSecond(double pps);
  /// The key shown as selected on the selected animation clip: column
  /// (pose) and key index, -1 for none. Only drawn, not edited, here.
  void setSelectedKey(int column, int key);
  int selectedKeyColumn() const { return keyColumn_; }
  int selectedKey() const { return key_; }

  /// Geometry used by painting and hit tests (widget coordinates).
  QRectF clipRect(int clip) const;
  double xToTime(double x) const;
  double timeToX(double t) const;

  QSize sizeHint() const override;
  QSize minimumSizeHint() const override { return {200, kRuler + kLane + 8}; }

  static constexpr int kRuler = 24, kLane = 28;

signals:
  void timeChanged(double t);
  void selectionChanged(int clip);

protected:
  void paintEvent(QPaintEvent*) override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;

private:
  enum class Drag { None, Scrub, Move, ResizeStart, ResizeEnd };
  void layoutLanes();
  void paintAnimation(QPainter& p, int clip, const QRectF& r, const QColor& color, int steps);

  Project* project_;
  double time_ = 0, pps_ = 100;
  int selected_ = -1;
  int keyColumn_ = -1, key_ = -1;
  std::vector<int> lane_;  // per clip
  int laneCount_ = 1;
  Drag drag_ = Drag::None;
  ft::Timeline before_;
  double grabTime_ = 0;
  ft::Clip grabClip_;
};

}  // namespace ftgui
