#pragma once
// A character's head without a character file (`--head`, format "gazebake-head"):
// where its head pivot and eyes are, which way it faces, and an optional neck.
// Tools such as the Blender add-on describe their rig this way (docs/characters.md).
#include <string>

#include "gazebake/character.h"
#include "gazebake/status.h"

namespace gazebake::io {

Result<CharacterHead> ParseCharacterHeadJson(const std::string& text, const std::string& source);
Result<CharacterHead> LoadCharacterHead(const std::string& path);

}  // namespace gazebake::io
