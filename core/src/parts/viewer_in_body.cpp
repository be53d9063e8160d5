#include "parts/viewer_in_body.h"

namespace gazebake::parts {

ViewerPose ViewerInBody::At(double t) const {
  if (!motion_) return viewer_.Sample(t);
  return InBodyFrame(viewer_.Sample(t), motion_->Sample(t), motion_spec_->rest);
}

ViewerPose ViewerInBody::StepAt(double t) {
  if (!motion_) return cursor_.Sample(t);
  if (!motion_cursor_) motion_cursor_.emplace(*motion_);
  return InBodyFrame(cursor_.Sample(t), motion_cursor_->Sample(t), motion_spec_->rest);
}

}  // namespace gazebake::parts
