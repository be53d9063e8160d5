#include "gazebake_io/character_head_io.h"

#include <cmath>
#include <optional>

#include "gazebake_io/file_io.h"
#include "support/json_fields.h"

namespace gazebake::io {

namespace {

Status ParseBones(const JsonObject& root, const nlohmann::json& list, const CharacterHead& head,
                  std::vector<HeadBone>& bones) {
  if (list.size() > 5) {
    return root.Error("bones", "at most 5 bones (torso, neck, head and two eyes)");
  }
  const Quat body = head.body_rotation;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string path = "bones[" + std::to_string(i) + "]";
    if (Status s = ExpectObject(list[i], root.source(), path); !s.ok()) return s;
    const JsonObject entry(list[i], root.source(), path);
    if (Status s = entry.OnlyFields({"name", "drives", "rest_rotation", "parent_rest_rotation",
                                     "driven_parent", "world_rotation"});
        !s.ok()) {
      return s;
    }
    HeadBone bone;
    if (Status s = entry.String("name", bone.name, true); !s.ok()) return s;
    if (bone.name.empty()) return entry.Error("name", "is empty");
    std::string drives;
    if (Status s = entry.String("drives", drives, true); !s.ok()) return s;
    const std::optional<RigPart> part = RigPartNamed(drives);
    if (!part) {
      return entry.Error("drives",
                         "expected \"torso\", \"neck\", \"head\", \"left_eye\" or \"right_eye\"");
    }
    if (*part == RigPart::kNeck && head.neck_share <= 0.0) {
      return entry.Error("drives", "a neck bone needs neck_pivot (and a neck_share above 0)");
    }
    bone.joint.part = *part;
    if (Status s = entry.UnitQuaternion("rest_rotation", bone.joint.rest_world, true); !s.ok())
      return s;
    if (Status s =
            entry.UnitQuaternion("parent_rest_rotation", bone.joint.parent_rest_world, false);
        !s.ok())
      return s;
    if (Status s = entry.Boolean("world_rotation", bone.world_rotation, false); !s.ok()) return s;
    for (const HeadBone& earlier : bones) {
      if (earlier.name == bone.name)
        return entry.Error("name", "'" + bone.name + "' is listed twice");
      if (earlier.joint.part == bone.joint.part) {
        return entry.Error("drives",
                           "'" + drives + "' is carried by '" + earlier.name + "' already");
      }
    }
    if (entry.Has("driven_parent") && !list[i]["driven_parent"].is_null()) {
      std::string parent;
      if (Status s = entry.String("driven_parent", parent, true); !s.ok()) return s;
      for (size_t k = 0; k < bones.size(); ++k) {
        if (bones[k].name == parent) bone.joint.driven_ancestor = static_cast<int>(k);
      }
      if (bone.joint.driven_ancestor < 0) {
        return entry.Error("driven_parent",
                           "'" + parent + "' is not a bone listed before this one");
      }
    }
    const RetargetJoint with_axes = WithRestAxes(bone.joint, body);
    bone.joint.forward = with_axes.forward;
    bone.joint.up = with_axes.up;
    bones.push_back(bone);
  }
  return Status::Ok();
}

}  // namespace

Result<HeadFile> ParseHeadFileJson(const std::string& text, const std::string& source) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  if (Status s = ExpectObject(parsed.value(), source, ""); !s.ok()) return s;
  const JsonObject root(parsed.value(), source, "");
  if (Status s =
          root.OnlyFields({"format", "version", "head_pivot", "left_eye", "right_eye",
                           "body_forward", "neck_pivot", "neck_share", "torso_pivot", "bones"});
      !s.ok()) {
    return s;
  }
  std::string format;
  if (Status s = root.String("format", format, true); !s.ok()) return s;
  if (format != "gazebake-head") return root.Error("format", "expected \"gazebake-head\"");
  double version = 0;
  if (Status s = root.Number("version", version, true); !s.ok()) return s;
  if (version != 1) return root.Error("version", "this gazebake reads head files of version 1");
  Vec3 pivot, left, right, forward = Vec3::UnitZ();
  if (Status s = root.Vector3("head_pivot", pivot, true); !s.ok()) return s;
  if (Status s = root.Vector3("left_eye", left, true); !s.ok()) return s;
  if (Status s = root.Vector3("right_eye", right, true); !s.ok()) return s;
  if (Status s = root.Vector3("body_forward", forward, false); !s.ok()) return s;
  const Vec3 horizontal(forward.x(), 0.0, forward.z());
  if (horizontal.norm() < 1e-6) return root.Error("body_forward", "must not be vertical");
  if ((left - right).norm() < 1e-4) return root.Error("right_eye", "at the same place as left_eye");
  CharacterHead head;
  const Vec3 z = horizontal.normalized();
  const Vec3 x = Vec3::UnitY().cross(z).normalized();
  Eigen::Matrix3d frame;
  frame.col(0) = x;
  frame.col(1) = z.cross(x);
  frame.col(2) = z;
  head.body_rotation = Quat(frame);
  head.head_pivot = pivot;
  head.left_eye_offset = head.body_rotation.conjugate() * (left - pivot);
  head.right_eye_offset = head.body_rotation.conjugate() * (right - pivot);
  // Side by side across the body, the left eye on the character's left (+X
  // of the body frame): stacked or swapped eyes would aim crossed or apart.
  const Vec3 across = head.left_eye_offset - head.right_eye_offset;
  if (std::abs(across.x()) < 0.5 * across.norm()) {
    return root.Error("right_eye",
                      "not beside left_eye across body_forward (the eyes are "
                      "stacked, one above or in front of the other)");
  }
  if (across.x() < 0.0) {
    return root.Error("left_eye",
                      "on the character's right of right_eye (facing body_forward): "
                      "the eyes are swapped");
  }
  if (root.Has("neck_pivot")) {
    if (Status s = root.Vector3("neck_pivot", head.neck_pivot, true); !s.ok()) return s;
    head.neck_share = 0.3;
    if (Status s = root.Number("neck_share", head.neck_share, false); !s.ok()) return s;
    if (head.neck_share < 0.0 || head.neck_share > 1.0) {
      return root.Error("neck_share", "must be within [0, 1]");
    }
  } else if (root.Has("neck_share")) {
    return root.Error("neck_share", "needs neck_pivot");
  }
  // Where a turning torso turns (models with a torso law): given, or a
  // typical chest's depth below the head's pivot.
  head.torso_pivot = pivot - Vec3(0.0, kTorsoBelowHeadM, 0.0);
  if (Status s = root.Vector3("torso_pivot", head.torso_pivot, false); !s.ok()) return s;
  HeadFile file;
  file.head = head;
  const nlohmann::json* bones = nullptr;
  if (Status s = root.Array("bones", bones, false); !s.ok()) return s;
  if (bones != nullptr) {
    if (Status s = ParseBones(root, *bones, head, file.bones); !s.ok()) return s;
  }
  return file;
}

Result<HeadFile> LoadHeadFile(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseHeadFileJson(text.value(), path);
}

BoneTrackStream::BoneTrackStream(const std::vector<HeadBone>& bones, const CharacterHead& head,
                                 const KeyOptions& keys)
    : bones_(bones), head_(head), keys_(keys), rotations_(bones.size()) {
  for (const HeadBone& bone : bones) {
    joints_.push_back(bone.joint);
    parents_.push_back(bone.joint.driven_ancestor);
  }
}

std::vector<TrackBone> BoneTrackStream::Empty() const {
  std::vector<TrackBone> out(bones_.size());
  for (size_t k = 0; k < bones_.size(); ++k) {
    out[k].name = bones_[k].name;
    out[k].drives = bones_[k].joint.part;
  }
  return out;
}

std::vector<TrackBone> BoneTrackStream::Append(const TrackFrames& chunk) {
  std::vector<TrackBone> out = Empty();
  if (bones_.empty() || chunk.size() == 0) return out;
  const std::vector<RetargetedJoint> retargeted =
      Retarget(joints_, head_.body_rotation, chunk, head_.neck_share, last_local_);
  last_local_.resize(bones_.size());
  last_rotation_.resize(bones_.size());
  const bool first_chunk = !started_;
  started_ = true;
  for (size_t k = 0; k < bones_.size(); ++k) {
    TrackBone& track = out[k];
    track.rotation.reserve(chunk.size());
    for (const Quat& local : retargeted[k].local) {
      Quat q = RestRelativeRotation(joints_[k], local);
      // One hemisphere throughout, starting with w >= 0: no sign flips between keys.
      const bool at_start = first_chunk && track.rotation.empty();
      const Quat& before = track.rotation.empty() ? last_rotation_[k] : track.rotation.back();
      if (at_start ? q.w() < 0.0 : q.dot(before) < 0.0) q.coeffs() = -q.coeffs();
      track.rotation.push_back(q);
    }
    last_local_[k] = retargeted[k].local.back();
    last_rotation_[k] = track.rotation.back();
    if (bones_[k].world_rotation) track.world_rotation = retargeted[k].world;
  }
  if (keys_.reduce) {
    t_.insert(t_.end(), chunk.t.begin(), chunk.t.end());
    for (size_t k = 0; k < bones_.size(); ++k) {
      rotations_[k].insert(rotations_[k].end(), out[k].rotation.begin(), out[k].rotation.end());
    }
    while (t_.size() > kKeyWindowFrames) CloseWindow(kKeyWindowFrames + 1, out);
  }
  return out;
}

std::vector<TrackBone> BoneTrackStream::Finish() {
  std::vector<TrackBone> out = Empty();
  if (keys_.reduce && !bones_.empty() && (first_window_ || t_.size() > 1)) {
    CloseWindow(t_.size(), out);
  }
  return out;
}

void BoneTrackStream::CloseWindow(size_t frames, std::vector<TrackBone>& out) {
  // Blender blends quaternion F-curves by components; each bone's world
  // rotation stays within the error (the budget shared down the chain).
  const std::vector<double> t(t_.begin(), t_.begin() + ptrdiff_t(frames));
  std::vector<std::vector<Quat>> rotations;
  for (const std::vector<Quat>& bone : rotations_) {
    rotations.emplace_back(bone.begin(), bone.begin() + ptrdiff_t(frames));
  }
  const std::vector<std::vector<size_t>> kept =
      ReduceJointKeys(t, rotations, parents_, RotationBlend::kNlerp, keys_.max_rotation_error_deg);
  for (size_t k = 0; k < bones_.size(); ++k) {
    // A later window's first key is the last one's last, given already.
    for (size_t i = first_window_ ? 0 : 1; i < kept[k].size(); ++i) {
      out[k].keys.push_back(first_frame_ + kept[k][i]);
    }
    rotations_[k].erase(rotations_[k].begin(), rotations_[k].begin() + ptrdiff_t(frames - 1));
  }
  t_.erase(t_.begin(), t_.begin() + ptrdiff_t(frames - 1));
  first_frame_ += frames - 1;
  first_window_ = false;
}

std::vector<TrackBone> BoneTracks(const std::vector<HeadBone>& bones, const CharacterHead& head,
                                  const TrackFrames& frames, const KeyOptions& keys) {
  if (bones.empty()) return {};
  BoneTrackStream stream(bones, head, keys);
  std::vector<TrackBone> out = stream.Append(frames);
  const std::vector<TrackBone> rest = stream.Finish();
  for (size_t k = 0; k < out.size(); ++k) {
    out[k].keys.insert(out[k].keys.end(), rest[k].keys.begin(), rest[k].keys.end());
  }
  return out;
}

}  // namespace gazebake::io
