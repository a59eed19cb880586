#include "landmark_panel.h"
#include "commands.h"

#include <QButtonGroup>
#include <QHBoxLayout>
#include <QLabel>
#include <QListWidget>
#include <QPainter>
#include <QPushButton>
#include <QRadioButton>
#include <QSvgRenderer>
#include <QVBoxLayout>

// The resources live in a static library: register them before first use.
static void initResources() { Q_INIT_RESOURCE(resources); }

namespace ftgui {

ReferenceFace::ReferenceFace(QWidget* parent) : QWidget(parent) {
  initResources();
  svg_ = new QSvgRenderer(QStringLiteral(":/landmarks_reference.svg"), this);
  setMinimumSize(180, 228);
  QSizePolicy sp(QSizePolicy::Preferred, QSizePolicy::Preferred);
  sp.setHeightForWidth(true);
  setSizePolicy(sp);
}

void ReferenceFace::setCurrent(int p) {
  current_ = p;
  update();
}

void ReferenceFace::paintEvent(QPaintEvent*) {
  QPainter painter(this);
  painter.setRenderHint(QPainter::Antialiasing);
  // Keep the drawing's aspect ratio, centred in the widget.
  const QSizeF doc = svg_->viewBoxF().size();
  const double s = std::min(width() / doc.width(), height() / doc.height());
  const QRectF target((width() - doc.width() * s) / 2, (height() - doc.height() * s) / 2,
                      doc.width() * s, doc.height() * s);
  svg_->render(&painter, target);
  const QString id = QStringLiteral("p%1").arg(current_);
  if (current_ < 0 || !svg_->elementExists(id)) return;
  const QRectF b = svg_->transformForElement(id).mapRect(svg_->boundsOnElement(id));
  const QPointF c(target.left() + b.center().x() * s, target.top() + b.center().y() * s);
  painter.setPen(QPen(QColor(255, 170, 0), 3));
  painter.setBrush(QColor(255, 200, 0, 70));
  painter.drawEllipse(c, 13 * s, 13 * s);
}

LandmarkPanel::LandmarkPanel(Project* project, QWidget* parent)
    : QWidget(parent), project_(project) {
  auto* lay = new QVBoxLayout(this);
  auto* models = new QHBoxLayout;
  modelGroup_ = new QButtonGroup(this);
  auto* rb = new QRadioButton(tr("Pick on &base"));
  auto* rt = new QRadioButton(tr("Pick on &target"));
  rb->setChecked(true);
  modelGroup_->addButton(rb, 0);
  modelGroup_->addButton(rt, 1);
  models->addWidget(rb);
  models->addWidget(rt);
  lay->addLayout(models);
  connect(modelGroup_, &QButtonGroup::idClicked, this,
          [this](int id) { setModel(Model(id)); });

  face_ = new ReferenceFace;
  lay->addWidget(face_);
  name_ = new QLabel;
  name_->setStyleSheet(QStringLiteral("font-weight: bold; font-size: 13pt;"));
  hint_ = new QLabel;
  hint_->setWordWrap(true);
  lay->addWidget(name_);
  lay->addWidget(hint_);

  list_ = new QListWidget;
  list_->setObjectName(QStringLiteral("landmarkList"));
  list_->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  for (int p = 0; p < kPointCount; ++p) list_->addItem(QString());
  lay->addWidget(list_, 1);
  connect(list_, &QListWidget::currentRowChanged, this, [this](int row) {
    if (!updating_ && row >= 0) setCurrent(row);
  });

  auto* buttons = new QHBoxLayout;
  auto* clear = new QPushButton(tr("Clear point"));
  connect(clear, &QPushButton::clicked, this, &LandmarkPanel::clearCurrent);
  buttons->addWidget(clear);
  buttons->addStretch();
  lay->addLayout(buttons);

  warnings_ = new QLabel;
  warnings_->setWordWrap(true);
  warnings_->setStyleSheet(QStringLiteral("color: #b35900;"));
  lay->addWidget(warnings_);

  connect(project_, &Project::landmarksChanged, this, [this](Model) { refresh(); });
  connect(project_, &Project::baseChanged, this, &LandmarkPanel::refresh);
  connect(project_, &Project::targetChanged, this, &LandmarkPanel::refresh);
  refresh();
}

void LandmarkPanel::setModel(Model m) {
  if (model_ == m) return;
  model_ = m;
  modelGroup_->button(int(m))->setChecked(true);
  refresh();
  emit modelChanged(m);
}

void LandmarkPanel::setCurrent(int p) {
  if (p < 0 || p >= kPointCount) return;
  current_ = p;
  refresh();
  emit currentChanged(p);
}

void LandmarkPanel::place(int vertex) {
  if (!project_->mesh(model_)) return;
  project_->undoStack()->push(new SetPointCommand(project_, model_, current_, vertex));
  // Advance to the next missing point after this one (wrapping), else stay.
  const auto& pts = project_->points(model_);
  for (int k = 1; k < kPointCount; ++k) {
    const int q = (current_ + k) % kPointCount;
    if (pts[q] < 0) {
      setCurrent(q);
      return;
    }
  }
  if (current_ + 1 < kPointCount) setCurrent(current_ + 1);
}

void LandmarkPanel::clearCurrent() {
  if (project_->points(model_)[current_] >= 0)
    project_->undoStack()->push(new SetPointCommand(project_, model_, current_, -1));
}

QStringList LandmarkPanel::warnings() const {
  const ft::Mesh* m = project_->mesh(model_);
  return m ? landmarkWarnings(project_->points(model_), m->positions) : QStringList{};
}

void LandmarkPanel::refresh() {
  updating_ = true;
  const auto& pts = project_->points(model_);
  for (int p = 0; p < kPointCount; ++p) {
    auto* item = list_->item(p);
    const bool placed = pts[p] >= 0;
    item->setText(QStringLiteral("%1  %2 — %3")
                      .arg(pointLabel(p), -2)
                      .arg(pointName(p))
                      .arg(placed ? QString::number(pts[p]) : tr("missing")));
    item->setForeground(placed ? QColor(30, 120, 40) : QColor(180, 40, 40));
  }
  list_->setCurrentRow(current_);
  updating_ = false;
  face_->setCurrent(current_);
  name_->setText(QStringLiteral("%1  %2").arg(pointLabel(current_), pointName(current_)));
  hint_->setText(pointHint(current_));
  const QStringList w = warnings();
  warnings_->setText(w.isEmpty() ? QString() : QStringLiteral("⚠ ") + w.join(QStringLiteral("\n⚠ ")));
}

}  // namespace ftgui
