#include "gazebake_io/character_head_io.h"

#include "gazebake_io/file_io.h"
#include "support/json_fields.h"

namespace gazebake::io {

Result<CharacterHead> ParseCharacterHeadJson(const std::string& text, const std::string& source) {
  Result<nlohmann::json> parsed = ParseJsonText(text, source);
  if (!parsed.ok()) return parsed.status();
  if (Status s = ExpectObject(parsed.value(), source, ""); !s.ok()) return s;
  const JsonObject root(parsed.value(), source, "");
  if (Status s = root.OnlyFields({"format", "version", "head_pivot", "left_eye", "right_eye",
                                  "body_forward", "neck_pivot", "neck_share"});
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
  return head;
}

Result<CharacterHead> LoadCharacterHead(const std::string& path) {
  Result<std::string> text = ReadTextFile(path);
  if (!text.ok()) return text.status();
  return ParseCharacterHeadJson(text.value(), path);
}

}  // namespace gazebake::io
