#pragma once
// The model file format "gazebake-model" (docs/model-file.md).
#include <cstdint>
#include <string>
#include <string_view>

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
// The same a piece at a time: Fnv1a(piece, hash) continues `hash` (start from
// kFnv1aStart), and HashHex writes a hash as Fnv1aHex does.
constexpr uint64_t kFnv1aStart = 0xcbf29ce484222325ull;
uint64_t Fnv1a(std::string_view bytes, uint64_t hash = kFnv1aStart);
std::string HashHex(uint64_t hash);

}  // namespace gazebake::io
