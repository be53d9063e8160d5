#include "gltf/rig_names.h"

#include <cassert>
#include <cstddef>
#include <nlohmann/json.hpp>

namespace gazebake::io {

extern const unsigned char kRigNames[];
extern const std::size_t kRigNamesSize;

namespace {

std::vector<std::string> Strings(const nlohmann::json& object, const char* key) {
  std::vector<std::string> out;
  if (!object.contains(key)) return out;
  for (const nlohmann::json& item : object[key]) out.push_back(item.get<std::string>());
  return out;
}

std::string String(const nlohmann::json& object, const char* key) {
  return object.contains(key) ? object[key].get<std::string>() : std::string();
}

}  // namespace

RigNames KnownRigNames() {
  const nlohmann::json table = nlohmann::json::parse(
      std::string(reinterpret_cast<const char*>(kRigNames), kRigNamesSize), nullptr, false);
  assert(!table.is_discarded() && table.value("format", "") == "gazebake-rig-names");
  RigNames names;
  for (const nlohmann::json& entry : table["profiles"]) {
    RigProfile profile;
    profile.name = String(entry, "name");
    profile.when = Strings(entry, "when");
    profile.aim = String(entry, "mode") == "aim";
    profile.left_eye = String(entry, "left_eye");
    profile.right_eye = String(entry, "right_eye");
    profile.head = String(entry, "head");
    profile.neck = String(entry, "neck");
    profile.torso = String(entry, "torso");
    profile.neck_alternatives = Strings(entry, "neck_alternatives");
    profile.blink = Strings(entry, "blink");
    profile.eye_bones = Strings(entry, "eye_bones");
    profile.note = String(entry, "note");
    names.profiles.push_back(profile);
  }
  const nlohmann::json& generic = table["generic"];
  for (auto [key, set] :
       {std::pair<const char*, std::set<std::string>*>{"left_eye", &names.left_eye},
        {"right_eye", &names.right_eye},
        {"head", &names.head},
        {"neck", &names.neck},
        {"torso", &names.torso},
        {"blink", &names.blink},
        {"blink_pair", &names.blink_pair}}) {
    for (const std::string& name : Strings(generic, key)) set->insert(name);
  }
  return names;
}

}  // namespace gazebake::io
