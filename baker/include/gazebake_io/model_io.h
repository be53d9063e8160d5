#pragma once
// The model file format "gazebake-model" (docs/model-file.md).
#include <string>

#include "gazebake/model.h"
#include "gazebake/status.h"

namespace gazebake::io {

// Parses and validates; messages name `source` and the field.
Result<GazeModel> ParseModelJson(const std::string& text, const std::string& source);
// An editable model file holding every parameter of `model`.
std::string ModelToJson(const GazeModel& model);
// A preset name, or else a path to a model file.
Result<GazeModel> LoadModel(const std::string& name_or_path);
// False for a preset name; true for anything else (read as a model file).
bool IsModelFile(const std::string& name_or_path);
// A stable 64-bit FNV-1a hash of the model's canonical file text, as 16 hex digits.
std::string ModelHash(const GazeModel& model);
std::string Fnv1aHex(const std::string& bytes);

}  // namespace gazebake::io
