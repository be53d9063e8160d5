#pragma once
// The viewer's head trajectory: keyframes in seconds, interpolated in between
// (positions linearly, rotations by slerp on a consistent hemisphere).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "gazebake/gaze_math.h"
#include "gazebake/status.h"

namespace gazebake {

struct ViewerKeyframe {
  double t = 0.0;  // seconds
  Vec3 position;   // metres, world
  Quat rotation;   // head orientation; the viewer looks along its -Z
};

struct ViewerPose {
  Vec3 position;
  Quat rotation;
};

// The same place and orientation, bit for bit (a keyframe's time aside): the
// viewer holds exactly still between two such keyframes.
inline bool SamePose(const ViewerPose& a, const ViewerPose& b) {
  return a.position == b.position && a.rotation.coeffs() == b.rotation.coeffs();
}
inline bool SamePose(const ViewerKeyframe& a, const ViewerKeyframe& b) {
  return a.position == b.position && a.rotation.coeffs() == b.rotation.coeffs();
}

// Raw keyframes as read, and where each came from so that errors can point
// there: `source` (a file) and `source_line[i]`, keyframe i's line
// ("walk.csv:12"), or for a format without lines its index in the file's
// keyframes ("walk.json: keyframes[3]"). Without a source: "keyframe 3".
// (Four bytes a keyframe, not a string each: a long recording holds millions.)
struct RawTrajectory {
  std::vector<ViewerKeyframe> keyframes;
  std::string source;
  std::vector<uint32_t> source_line;
};

// Checks: at least one keyframe, finite values, strictly increasing times,
// non-zero rotations (any length: rotations are normalised, as a quaternion's
// length carries no meaning, but a zero one has no rotation at all).
Status ValidateTrajectory(const RawTrajectory& raw);

class ViewerTrajectory {
 public:
  // Precondition: ValidateTrajectory(raw).ok().
  explicit ViewerTrajectory(const RawTrajectory& raw);

  double StartTime() const { return keyframes_.front().t; }
  double EndTime() const { return keyframes_.back().t; }
  const std::vector<ViewerKeyframe>& keyframes() const { return keyframes_; }

  // Pose at time t, clamped to the keyframe range. O(log n).
  ViewerPose Sample(double t) const;
  // The end of the stretch from t over which the pose is exactly the same
  // (keyframes equal in position and rotation, or past the last): t when it
  // moves at t, infinity when it never moves again.
  double StillUntil(double t) const;
  // A bound on the speed (m/s) over [t0, t1] of a point held `lever_m` from
  // the viewer's tracked pose: each segment's speed plus its turn rate times
  // the lever, the largest over the segments that overlap.
  double MaxPointSpeed(double t0, double t1, double lever_m) const;

 private:
  ViewerPose Interpolate(size_t segment, double t) const;
  // The same, with the segment's SetUpSlerp of its two rotations.
  ViewerPose Interpolate(size_t segment, double t, const SlerpSetup& slerp) const;
  std::vector<ViewerKeyframe> keyframes_;  // unit rotations, each in the hemisphere of the previous
  friend class TrajectoryCursor;
};

// Sequential sampling for non-decreasing times: amortised O(1) per sample.
class TrajectoryCursor {
 public:
  explicit TrajectoryCursor(const ViewerTrajectory& trajectory) : trajectory_(trajectory) {}
  ViewerPose Sample(double t);

 private:
  const ViewerTrajectory& trajectory_;
  size_t segment_ = 0;
  // The current segment's rotations set up for slerp (for this many samples in it).
  size_t slerp_segment_ = static_cast<size_t>(-1);
  SlerpSetup slerp_;
};

}  // namespace gazebake
