// Every user edit of the document as an undoable command.
#pragma once
#include "project.h"

#include <QUndoCommand>

namespace ftgui {

/// Places (or clears, vertex -1) one of the 16 points of a model. `text`
/// names the step in the Edit menu ("Place forehead" when empty).
class SetPointCommand : public QUndoCommand {
public:
  SetPointCommand(Project* project, Model model, int point, int vertex, const QString& text = QString());
  void undo() override;
  void redo() override;

private:
  Project* project_;
  Model model_;
  int point_, old_, new_;
};

/// Replaces the whole timeline (it is small): add, move, resize, delete, reset.
class TimelineCommand : public QUndoCommand {
public:
  TimelineCommand(Project* project, ft::Timeline before, ft::Timeline after, const QString& text);
  void undo() override;
  void redo() override;

private:
  Project* project_;
  ft::Timeline before_, after_;
};

}  // namespace ftgui
