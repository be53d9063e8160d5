// TrackToJson: a whole track held in memory, written as text.
#include <string>

#include "formats/track_text.h"
#include "gazebake_io/text_escape.h"
#include "gazebake_io/track_io.h"

namespace gazebake::io {

std::string TrackToJson(const GazeTrack& track, const TrackHeader& header,
                        const std::vector<TrackBone>& bones) {
  std::string out;
  out.reserve(256 + track.events.size() * 80 + track.frames.size() * 200);
  AppendTrackOpening(out, header);
  out += "  \"events\": [\n";
  const Scene* scene = header.scene ? &*header.scene : nullptr;
  for (size_t i = 0; i < track.events.size(); ++i) {
    AppendEvent(out, track.events[i], scene);
    out += i + 1 < track.events.size() ? ",\n" : "\n";
  }
  out += "  ],\n";
  out += "  \"frames\": {\n";
  const std::vector<FrameColumn> columns = FrameColumns(track.frames);
  for (size_t i = 0; i < columns.size(); ++i) {
    AppendColumnStart(out, columns[i]);
    AppendColumnValues(out, columns[i], false);
    AppendColumnEnd(out, i + 1 == columns.size());
  }
  out += bones.empty() ? "  }\n" : "  },\n";
  if (!bones.empty()) {
    out += "  \"bones\": [\n";
    for (size_t i = 0; i < bones.size(); ++i) {
      const TrackBone& bone = bones[i];
      out += "   {\n    \"name\": " + JsonQuoted(bone.name) + ",\n";
      out += "    \"drives\": \"";
      out += RigPartName(bone.drives);
      out += "\",\n";
      const bool world = !bone.world_rotation.empty();
      if (!bone.keys.empty()) {
        out += "    \"keys\": [";
        for (size_t k = 0; k < bone.keys.size(); ++k) {
          if (k > 0) out += ",";
          out += std::to_string(bone.keys[k]);
        }
        out += "],\n";
      }
      const FrameColumn rotation{"rotation", nullptr, 0, &bone.rotation};
      AppendColumnStart(out, rotation);
      AppendColumnValues(out, rotation, false);
      AppendColumnEnd(out, !world);
      if (world) {
        const FrameColumn world_rotation{"world_rotation", nullptr, 0, &bone.world_rotation};
        AppendColumnStart(out, world_rotation);
        AppendColumnValues(out, world_rotation, false);
        AppendColumnEnd(out, true);
      }
      out += i + 1 < bones.size() ? "   },\n" : "   }\n";
    }
    out += "  ]\n";
  }
  out += "}\n";
  return out;
}

}  // namespace gazebake::io
