#include "commands.h"

namespace ftgui {

SetPointCommand::SetPointCommand(Project* project, Model model, int point, int vertex, const QString& text)
    : project_(project), model_(model), point_(point), old_(project->points(model)[point]),
      new_(vertex) {
  if (!text.isEmpty()) setText(text);
  else setText(vertex < 0 ? QObject::tr("Clear %1").arg(pointName(point))
                          : QObject::tr("Place %1").arg(pointName(point)));
}

void SetPointCommand::undo() { project_->setPoint(model_, point_, old_); }
void SetPointCommand::redo() { project_->setPoint(model_, point_, new_); }

TimelineCommand::TimelineCommand(Project* project, ft::Timeline before, ft::Timeline after,
                                 const QString& text)
    : project_(project), before_(std::move(before)), after_(std::move(after)) {
  setText(text);
}

void TimelineCommand::undo() { project_->setTimeline(before_); }
void TimelineCommand::redo() { project_->setTimeline(after_); }

}  // namespace ftgui
