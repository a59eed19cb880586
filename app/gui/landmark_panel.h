// Guided landmark picking (METHOD.md §1): a reference face with the point to
// place highlighted, its name and a hint, the list of the 16 points placed or
// missing, and which model is being picked. Clicking a view calls place().
#pragma once
#include "project.h"

#include <QWidget>

class QButtonGroup;
class QLabel;
class QListWidget;
class QSvgRenderer;

namespace ftgui {

/// The reference SVG with a highlight circle around the current point.
class ReferenceFace : public QWidget {
  Q_OBJECT
public:
  explicit ReferenceFace(QWidget* parent = nullptr);
  void setCurrent(int p);
  QSize sizeHint() const override { return {240, 304}; }
  bool hasHeightForWidth() const override { return true; }
  int heightForWidth(int w) const override { return w * 380 / 300; }

protected:
  void paintEvent(QPaintEvent*) override;

private:
  QSvgRenderer* svg_;
  int current_ = 0;
};

class LandmarkPanel : public QWidget {
  Q_OBJECT
public:
  LandmarkPanel(Project* project, QWidget* parent = nullptr);

  Model model() const { return model_; }
  void setModel(Model m);
  int current() const { return current_; }
  void setCurrent(int p);
  /// Places the current point of the current model on `vertex` (an undoable
  /// command) and moves on to the next missing point.
  void place(int vertex);
  /// Clears the current point (undoable).
  void clearCurrent();
  QStringList warnings() const;

signals:
  void currentChanged(int point);
  void modelChanged(ftgui::Model model);

private:
  void refresh();

  Project* project_;
  Model model_ = Model::Base;
  int current_ = 0;
  ReferenceFace* face_;
  QLabel* name_;
  QLabel* hint_;
  QLabel* warnings_;
  QListWidget* list_;
  QButtonGroup* modelGroup_;
  bool updating_ = false;
};

}  // namespace ftgui
