#include "timeline_widget.h"
#include "commands.h"
#include "mesh_view.h"

#include <QMouseEvent>
#include <QPainter>
#include <QWheelEvent>
#include <cmath>

namespace ftgui {

namespace {
constexpr double kLeft = 8;        // px before t = 0
constexpr double kEdge = 6;        // px of a clip edge that resizes
constexpr double kMinLength = 0.05;  // s

QColor poseColor(const std::string& name) {
  return regionColor(int(qHash(QString::fromStdString(name)) % ft::kLandmarkCount)).lighter(115);
}
}  // namespace

TimelineWidget::TimelineWidget(Project* project, QWidget* parent)
    : QWidget(parent), project_(project) {
  setMouseTracking(true);
  setFocusPolicy(Qt::ClickFocus);
  connect(project_, &Project::timelineChanged, this, [this] {
    if (selected_ >= int(project_->timeline().clips.size())) setSelected(-1);
    layoutLanes();
    updateGeometry();
    update();
  });
  layoutLanes();
}

void TimelineWidget::setTime(double t) {
  t = std::max(0.0, t);
  if (t == time_) return;
  time_ = t;
  update();
  emit timeChanged(t);
}

void TimelineWidget::setSelected(int clip) {
  if (clip == selected_) return;
  selected_ = clip;
  update();
  emit selectionChanged(clip);
}

void TimelineWidget::setSelectedKey(int column, int key) {
  if (column == keyColumn_ && key == key_) return;
  keyColumn_ = column;
  key_ = key;
  update();
}

void TimelineWidget::setPixelsPerSecond(double pps) {
  pps_ = std::clamp(pps, 10.0, 1000.0);
  updateGeometry();
  update();
}

double TimelineWidget::xToTime(double x) const { return (x - kLeft) / pps_; }
double TimelineWidget::timeToX(double t) const { return kLeft + t * pps_; }

void TimelineWidget::layoutLanes() {
  // Greedy lanes in clip order: a clip goes to the first lane where it
  // overlaps nothing, so overlapping clips (which add) stay visible.
  const auto& clips = project_->timeline().clips;
  lane_.assign(clips.size(), 0);
  laneCount_ = 1;
  for (size_t i = 0; i < clips.size(); ++i) {
    for (int l = 0;; ++l) {
      bool free = true;
      for (size_t j = 0; j < i && free; ++j)
        if (lane_[j] == l && clips[j].start < clips[i].end && clips[i].start < clips[j].end)
          free = false;
      if (free) {
        lane_[i] = l;
        laneCount_ = std::max(laneCount_, l + 1);
        break;
      }
    }
  }
}

QRectF TimelineWidget::clipRect(int i) const {
  const auto& c = project_->timeline().clips[size_t(i)];
  return QRectF(timeToX(c.start), kRuler + 4 + lane_[size_t(i)] * kLane, (c.end - c.start) * pps_,
                kLane - 4);
}

QSize TimelineWidget::sizeHint() const {
  const double d = std::max(project_->timeline().duration(), time_) + 4;
  return QSize(int(timeToX(d)), kRuler + 8 + std::max(laneCount_ + 1, 3) * kLane);
}

void TimelineWidget::paintEvent(QPaintEvent*) {
  QPainter p(this);
  p.setRenderHint(QPainter::Antialiasing);
  p.fillRect(rect(), QColor(42, 44, 50));
  // Lanes
  for (int l = 0; l < std::max(laneCount_ + 1, 3); ++l)
    p.fillRect(QRectF(0, kRuler + 2 + l * kLane, width(), kLane),
               l % 2 ? QColor(48, 50, 57) : QColor(44, 46, 52));
  // Ruler: a tick every frame when zoomed in, labels every second.
  p.fillRect(QRectF(0, 0, width(), kRuler), QColor(30, 31, 36));
  const double fps = std::max(1.0, project_->timeline().fps);
  const double end = xToTime(width());
  const double minor = pps_ / fps >= 6 ? 1 / fps : (pps_ >= 40 ? 0.1 : 0.5);
  p.setPen(QColor(120, 124, 135));
  for (int k = 0; k * minor <= end; ++k) p.drawLine(QPointF(timeToX(k * minor), kRuler - 5), QPointF(timeToX(k * minor), kRuler));
  QFont f = font();
  f.setPointSizeF(8);
  p.setFont(f);
  for (int s = 0; s <= end; ++s) {
    const double x = timeToX(s);
    p.setPen(QColor(200, 204, 212));
    p.drawLine(QPointF(x, 4), QPointF(x, kRuler));
    p.drawText(QPointF(x + 3, 12), QStringLiteral("%1s").arg(s));
  }
  // Clips: body with the weight envelope drawn inside.
  const auto& clips = project_->timeline().clips;
  for (size_t i = 0; i < clips.size(); ++i) {
    const auto& c = clips[i];
    const QRectF r = clipRect(int(i));
    const QColor col = poseColor(c.pose);
    p.setPen(QPen(int(i) == selected_ ? QColor(255, 255, 255) : col.darker(160), int(i) == selected_ ? 2 : 1));
    p.setBrush(col.darker(130));
    p.drawRoundedRect(r, 4, 4);
    const int steps = std::max(2, int(r.width() / 3));
    if (c.isAnimation()) {
      paintAnimation(p, int(i), r, col, steps);
      continue;
    }
    QPolygonF env;
    for (int k = 0; k <= steps; ++k) {
      const double t = c.start + (c.end - c.start) * k / steps;
      const double w = std::clamp(c.weightAt(t) / std::max(1.0, std::abs(c.weight)), 0.0, 1.0);
      env << QPointF(timeToX(t), r.bottom() - 2 - w * (r.height() - 4));
    }
    p.setPen(QPen(col.lighter(150), 1.5));
    p.setBrush(Qt::NoBrush);
    p.drawPolyline(env);
    p.setPen(QColor(255, 255, 255));
    p.drawText(r.adjusted(6, 0, -4, 0), Qt::AlignVCenter | Qt::AlignLeft,
               QStringLiteral("%1  ×%2").arg(QString::fromStdString(c.pose)).arg(c.weight, 0, 'g', 3));
  }
  // Cursor
  const double x = timeToX(time_);
  p.setPen(QPen(QColor(255, 80, 60), 2));
  p.drawLine(QPointF(x, 0), QPointF(x, height()));
  p.setBrush(QColor(255, 80, 60));
  p.drawPolygon(QPolygonF({QPointF(x - 6, 0), QPointF(x + 6, 0), QPointF(x, 8)}));
}

void TimelineWidget::paintAnimation(QPainter& p, int i, const QRectF& r, const QColor& col, int steps) {
  const ft::Clip& c = project_->timeline().clips[size_t(i)];
  // Hatched, so an animation does not pass for a pose clip.
  p.setPen(Qt::NoPen);
  p.setBrush(QBrush(col.darker(160), Qt::BDiagPattern));
  p.drawRoundedRect(r, 4, 4);
  // The label on a dark plate under the curves: the curves and the
  // selected key stay in view, the text stays readable.
  const QString label = QStringLiteral("▶ %1  (%2 keys, %3 poses)  ×%4")
                            .arg(QString::fromStdString(c.pose))
                            .arg(c.keys.times.size())
                            .arg(c.keys.poses.size())
                            .arg(c.weight, 0, 'g', 3);
  const QRect box = p.fontMetrics().boundingRect(label);
  const QRectF text = QRectF(box).adjusted(-3, 0, 3, 0).translated(r.left() + 6, r.top() + 2 - box.top());
  p.setPen(Qt::NoPen);
  p.setBrush(QColor(20, 20, 24, 170));
  p.drawRoundedRect(text.intersected(r), 3, 3);
  p.setPen(QColor(255, 255, 255));
  p.drawText(r.adjusted(6, 2, -4, 0), Qt::AlignTop | Qt::AlignLeft, label);
  // The selected pose's curve on the selected clip, else the largest
  // weight of any pose, scaled to the clip's largest key.
  const int column = i == selected_ ? keyColumn_ : -1;
  const bool one = column >= 0 && column < int(c.keys.poses.size());
  double top = 1e-9;
  for (const auto& row : c.keys.weights)
    for (size_t k = 0; k < row.size(); ++k)
      if (!one || int(k) == column) top = std::max(top, std::abs(row[k]));
  auto level = [&](const std::vector<double>& v) {
    double x = 0;
    for (size_t k = 0; k < v.size(); ++k)
      if (!one || int(k) == column) x = std::max(x, std::abs(v[k]));
    return std::clamp(x / top, 0.0, 1.0);
  };
  auto yOf = [&](double l) { return r.bottom() - 3 - l * (r.height() - 6); };
  QPolygonF curve;
  for (int k = 0; k <= steps; ++k) {
    const double t = c.start + (c.end - c.start) * k / steps;
    curve << QPointF(timeToX(t), yOf(level(c.keys.valuesAt(c.offset + t - c.start))));
  }
  p.setPen(QPen(col.lighter(160), 1.5));
  p.setBrush(Qt::NoBrush);
  p.drawPolyline(curve);
  // Key ticks along the bottom edge, when they are not packed too tightly.
  const auto& times = c.keys.times;
  const bool ticks = times.size() < 2 || (times.back() - times.front()) / double(times.size() - 1) * pps_ >= 3;
  p.setPen(QPen(col.lighter(180), 1));
  for (size_t k = 0; k < times.size(); ++k) {
    const double t = c.timeOfKey(times[k]);
    if (t < c.start - 1e-9 || t > c.end + 1e-9) continue;
    const double x = timeToX(t);
    if (ticks) p.drawLine(QPointF(x, r.bottom() - 4), QPointF(x, r.bottom()));
    if (i == selected_ && int(k) == key_) {
      const double y = one ? yOf(std::clamp(std::abs(c.keys.weights[k][size_t(column)]) / top, 0.0, 1.0))
                           : yOf(level(c.keys.weights[k]));
      p.setPen(QPen(QColor(255, 255, 255), 1.5));
      p.setBrush(QColor(255, 210, 60));
      p.drawPolygon(QPolygonF({QPointF(x, y - 5), QPointF(x + 5, y), QPointF(x, y + 5), QPointF(x - 5, y)}));
      p.setPen(QPen(col.lighter(180), 1));
    }
  }
}

void TimelineWidget::mousePressEvent(QMouseEvent* e) {
  if (e->button() != Qt::LeftButton) return;
  const QPointF pos = e->pos();
  if (pos.y() < kRuler) {
    drag_ = Drag::Scrub;
    setTime(xToTime(pos.x()));
    return;
  }
  const auto& clips = project_->timeline().clips;
  for (int i = int(clips.size()) - 1; i >= 0; --i) {
    const QRectF r = clipRect(i);
    if (!r.adjusted(-2, 0, 2, 0).contains(pos)) continue;
    setSelected(i);
    before_ = project_->timeline();
    grabTime_ = xToTime(pos.x());
    grabClip_ = clips[size_t(i)];
    if (pos.x() - r.left() < kEdge) drag_ = Drag::ResizeStart;
    else if (r.right() - pos.x() < kEdge) drag_ = Drag::ResizeEnd;
    else drag_ = Drag::Move;
    return;
  }
  setSelected(-1);
  drag_ = Drag::Scrub;
  setTime(xToTime(pos.x()));
}

void TimelineWidget::mouseMoveEvent(QMouseEvent* e) {
  const QPointF pos = e->pos();
  if (drag_ == Drag::None) {
    // Resize cursor over clip edges.
    Qt::CursorShape shape = Qt::ArrowCursor;
    for (int i = 0; i < int(project_->timeline().clips.size()); ++i) {
      const QRectF r = clipRect(i);
      if (r.adjusted(-2, 0, 2, 0).contains(pos))
        shape = (pos.x() - r.left() < kEdge || r.right() - pos.x() < kEdge) ? Qt::SizeHorCursor
                                                                             : Qt::OpenHandCursor;
    }
    setCursor(shape);
    return;
  }
  if (drag_ == Drag::Scrub) {
    setTime(xToTime(pos.x()));
    return;
  }
  if (selected_ < 0) return;
  // Snap to frames so exports land on whole frames.
  const double fps = std::max(1.0, project_->timeline().fps);
  const double dt = std::round((xToTime(pos.x()) - grabTime_) * fps) / fps;
  ft::Timeline t = before_;
  ft::Clip& c = t.clips[size_t(selected_)];
  c = grabClip_;
  if (drag_ == Drag::Move) {
    const double len = c.end - c.start;
    c.start = std::max(0.0, grabClip_.start + dt);
    c.end = c.start + len;
  } else if (c.isAnimation()) {
    // Trimming: the keys stay where they are on the timeline, the edges
    // only cover or uncover them, and never go past the animation's ends.
    if (drag_ == Drag::ResizeStart) {
      const double lo = std::max(0.0, grabClip_.start - grabClip_.offset);
      c.start = std::clamp(grabClip_.start + dt, lo, c.end - kMinLength);
      c.offset = grabClip_.offset + (c.start - grabClip_.start);
    } else {
      const double hi = std::max(c.start + kMinLength, c.timeOfKey(c.keys.duration()));
      c.end = std::clamp(grabClip_.end + dt, c.start + kMinLength, hi);
    }
  } else if (drag_ == Drag::ResizeStart) {
    c.start = std::clamp(grabClip_.start + dt, 0.0, c.end - kMinLength);
  } else {
    c.end = std::max(c.start + kMinLength, grabClip_.end + dt);
  }
  project_->setTimeline(t);
}

void TimelineWidget::mouseReleaseEvent(QMouseEvent*) {
  const Drag d = drag_;
  drag_ = Drag::None;
  if (d == Drag::None || d == Drag::Scrub || selected_ < 0) return;
  const auto& now = project_->timeline().clips[size_t(selected_)];
  const auto& was = before_.clips[size_t(selected_)];
  if (now.start == was.start && now.end == was.end) return;
  project_->undoStack()->push(new TimelineCommand(project_, before_, project_->timeline(),
                                                  d == Drag::Move ? tr("Move clip") : tr("Resize clip")));
}

void TimelineWidget::wheelEvent(QWheelEvent* e) {
  if (e->modifiers() & Qt::ControlModifier) {
    setPixelsPerSecond(pps_ * (e->angleDelta().y() > 0 ? 1.25 : 0.8));
    e->accept();
    return;
  }
  QWidget::wheelEvent(e);
}

}  // namespace ftgui
