// TrackStreamWriter: a track written a chunk at a time through scratch files.
#include <cassert>
#include <string>
#include <string_view>
#include <utility>

#include "formats/track_text.h"
#include "gazebake_io/text_escape.h"
#include "gazebake_io/track_io.h"

namespace gazebake::io {

Status TrackStreamWriter::Append(const TrackFrames& chunk) {
  if (chunk.size() == 0) return Status::Ok();
  const std::vector<FrameColumn> columns = FrameColumns(chunk);
  if (spills_.empty()) {
    for (size_t i = 0; i < columns.size(); ++i) {
      Result<SpillFile> spill = SpillFile::Create(out_path_);
      if (!spill.ok()) return spill.status();
      spills_.push_back(std::move(spill).value());
      column_names_.emplace_back(columns[i].name);
    }
  }
  // A model's channels are in every frame or in none.
  assert(columns.size() == spills_.size());
  for (size_t i = 0; i < columns.size(); ++i) {
    text_.clear();
    AppendColumnValues(text_, columns[i], frames_ > 0);
    if (Status s = spills_[i].Append(text_); !s.ok()) return s;
  }
  frames_ += chunk.size();
  return Status::Ok();
}

Status TrackStreamWriter::AppendEvents(const std::vector<GazeEvent>& events, const Scene* scene) {
  if (events.empty()) return Status::Ok();
  if (!events_spill_) {
    Result<SpillFile> spill = SpillFile::Create(out_path_);
    if (!spill.ok()) return spill.status();
    events_spill_.emplace(std::move(spill).value());
  }
  text_.clear();
  for (const GazeEvent& event : events) {
    if (events_++ > 0) text_ += ",\n";
    AppendEvent(text_, event, scene);
  }
  return events_spill_->Append(text_);
}

Status TrackStreamWriter::AppendBones(const std::vector<TrackBone>& bones) {
  auto spill = [&](std::optional<SpillFile>& file, const std::string& text) -> Status {
    if (!file) {
      Result<SpillFile> created = SpillFile::Create(out_path_);
      if (!created.ok()) return created.status();
      file.emplace(std::move(created).value());
    }
    return file->Append(text);
  };
  if (bones_.empty()) {
    for (const TrackBone& bone : bones) {
      BoneSpill& spilled = bones_.emplace_back();
      spilled.name = bone.name;
      spilled.drives = bone.drives;
      spilled.world = !bone.world_rotation.empty();
    }
  }
  assert(bones.size() == bones_.size());
  for (size_t i = 0; i < bones.size(); ++i) {
    BoneSpill& spilled = bones_[i];
    const TrackBone& bone = bones[i];
    text_.clear();
    AppendColumnValues(text_, FrameColumn{"rotation", nullptr, 0, &bone.rotation},
                       spilled.rows > 0);
    if (Status s = spill(spilled.rotation, text_); !s.ok()) return s;
    if (spilled.world) {
      text_.clear();
      AppendColumnValues(text_, FrameColumn{"world_rotation", nullptr, 0, &bone.world_rotation},
                         spilled.rows > 0);
      if (Status s = spill(spilled.world_rotation, text_); !s.ok()) return s;
    }
    spilled.rows += bone.rotation.size();
    text_.clear();
    for (size_t key : bone.keys) {
      if (spilled.keys++ > 0) text_ += ",";
      text_ += std::to_string(key);
    }
    if (Status s = spill(spilled.key_list, text_); !s.ok()) return s;
  }
  return Status::Ok();
}

Status TrackStreamWriter::Stage(const TrackHeader& header, StagedOutputs& staged) {
  assert(frames_ > 0);
  return staged.AddWritten(out_path_, [&](OutputFile& file) -> Status {
    std::string text;
    AppendTrackOpening(text, header);
    text += "  \"events\": [\n";
    if (events_spill_) {
      if (Status s = file.Write(text); !s.ok()) return s;
      if (Status s = events_spill_->CopyTo(file); !s.ok()) return s;
      // clear() then append: GCC 12 warns falsely (-Wrestrict) on assigning a literal here.
      text.clear();
      text += "\n";
    }
    text += "  ],\n";
    text += "  \"frames\": {\n";
    for (size_t i = 0; i < spills_.size(); ++i) {
      AppendColumnStart(text, FrameColumn{column_names_[i].c_str()});
      if (Status s = file.Write(text); !s.ok()) return s;
      if (Status s = spills_[i].CopyTo(file); !s.ok()) return s;
      text.clear();
      AppendColumnEnd(text, i + 1 == spills_.size());
    }
    text += bones_.empty() ? "  }\n" : "  },\n";
    if (!bones_.empty()) {
      // As TrackToJson writes them.
      text += "  \"bones\": [\n";
      for (size_t i = 0; i < bones_.size(); ++i) {
        BoneSpill& bone = bones_[i];
        text += "   {\n    \"name\": " + JsonQuoted(bone.name) + ",\n";
        text += "    \"drives\": \"";
        text += RigPartName(bone.drives);
        text += "\",\n";
        if (bone.keys > 0) {
          text += "    \"keys\": [";
          if (Status s = file.Write(text); !s.ok()) return s;
          if (Status s = bone.key_list->CopyTo(file); !s.ok()) return s;
          text.clear();
          text += "],\n";
        }
        const std::pair<const char*, SpillFile*> columns[] = {
            {"rotation", &*bone.rotation},
            {"world_rotation", bone.world ? &*bone.world_rotation : nullptr}};
        for (const auto& [name, spill] : columns) {
          if (spill == nullptr) continue;
          AppendColumnStart(text, FrameColumn{name});
          if (Status s = file.Write(text); !s.ok()) return s;
          if (Status s = spill->CopyTo(file); !s.ok()) return s;
          text.clear();
          AppendColumnEnd(text, !bone.world || std::string_view(name) == "world_rotation");
        }
        text += i + 1 < bones_.size() ? "   },\n" : "   }\n";
      }
      text += "  ]\n";
    }
    text += "}\n";
    return file.Write(text);
  });
}

}  // namespace gazebake::io
