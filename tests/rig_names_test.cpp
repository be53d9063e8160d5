// The rig-name table (blender_addon/gazebake_blender/rig_names.json), shared
// by the C++ detector and the Blender add-on: well formed, and every known rig
// it lists is detected from its own bone names.
#include <gtest/gtest.h>

#include <cctype>
#include <nlohmann/json.hpp>
#include <set>

#include "gazebake_io/rig.h"
#include "test_support.h"

namespace gazebake {
namespace {

using nlohmann::json;
using testing::ReadFile;
using testing::SourcePath;
using testing::TempDir;

json Table() {
  return json::parse(ReadFile(SourcePath("blender_addon/gazebake_blender/rig_names.json")));
}

TEST(RigNames, TableIsWellFormed) {
  const json table = Table();
  EXPECT_EQ(table["format"], "gazebake-rig-names");
  EXPECT_EQ(table["version"], 1);
  std::set<std::string> names;
  for (const json& profile : table["profiles"]) {
    const std::string name = profile["name"].get<std::string>();
    EXPECT_TRUE(names.insert(name).second) << "two profiles named " << name;
    EXPECT_FALSE(profile["when"].empty()) << name;
    EXPECT_TRUE(profile["mode"] == "rotation" || profile["mode"] == "aim") << name;
    for (const char* key : {"left_eye", "right_eye", "head"}) {
      EXPECT_TRUE(profile.contains(key) && profile[key].is_string()) << name << ": " << key;
    }
    if (profile["mode"] == "aim") {
      EXPECT_TRUE(profile.contains("eye_bones")) << name;
    }
  }
  // Generic names are normalised: lower-case letters and digits only.
  for (const auto& [key, list] : table["generic"].items()) {
    if (key == "comment") continue;
    for (const json& item : list) {
      const std::string name = item.get<std::string>();
      for (char c : name) {
        EXPECT_TRUE(std::islower(static_cast<unsigned char>(c)) ||
                    std::isdigit(static_cast<unsigned char>(c)))
            << key << ": '" << name << "' is not normalised";
      }
    }
  }
}

// A glTF whose nodes are the given names, all children of one root, the eyes
// 6.4 cm apart in front of the head.
std::string CharacterWithNodes(const TempDir& dir, const std::vector<std::string>& names,
                               const std::string& left, const std::string& right) {
  json nodes = json::array({{{"name", "Root"}, {"children", json::array()}}});
  for (const std::string& name : names) {
    json node = {{"name", name}, {"translation", {0.0, 1.5, 0.0}}};
    if (name == left) node["translation"] = {0.032, 1.6, 0.07};
    if (name == right) node["translation"] = {-0.032, 1.6, 0.07};
    nodes[0]["children"].push_back(nodes.size());
    nodes.push_back(node);
  }
  const json document = {{"asset", {{"version", "2.0"}}},
                         {"scene", 0},
                         {"scenes", {{{"nodes", {0}}}}},
                         {"nodes", nodes}};
  dir.Write("rig.gltf", document.dump());
  return dir.Path("rig.gltf");
}

TEST(RigNames, EveryKnownRigIsDetectedFromItsBoneNames) {
  const json table = Table();
  for (const json& profile : table["profiles"]) {
    const std::string name = profile["name"].get<std::string>();
    std::vector<std::string> nodes = profile["when"].get<std::vector<std::string>>();
    std::set<std::string> present(nodes.begin(), nodes.end());
    for (const char* key : {"left_eye", "right_eye", "head", "neck"}) {
      if (profile.contains(key) && present.insert(profile[key].get<std::string>()).second) {
        nodes.push_back(profile[key].get<std::string>());
      }
    }
    const bool aim = profile["mode"] == "aim";
    if (aim) {
      for (const json& bone : profile["eye_bones"]) {
        if (present.insert(bone.get<std::string>()).second)
          nodes.push_back(bone.get<std::string>());
      }
    }
    const std::string left = aim ? profile["eye_bones"][0] : profile["left_eye"];
    const std::string right = aim ? profile["eye_bones"][1] : profile["right_eye"];
    const TempDir dir;
    const std::string path = CharacterWithNodes(dir, nodes, left, right);
    auto character = io::LoadGltfCharacter(path);
    ASSERT_TRUE(character.ok()) << name << ": " << character.status().message();
    const io::RigDetection detection = io::DetectRig(character.value());
    auto node_name = [&](int node) {
      return node < 0 ? std::string("MISSING") : character.value().nodes[size_t(node)].name;
    };
    if (profile["mode"] == "aim") {
      // glTF carries no constraints: the eyes are the bones the targets turn.
      bool noted = false;
      for (const std::string& note : detection.notes) noted |= note.find(name) != std::string::npos;
      EXPECT_TRUE(noted) << name;
      EXPECT_EQ(node_name(detection.rig.left_eye.node), left) << name;
      EXPECT_EQ(node_name(detection.rig.right_eye.node), right) << name;
      continue;
    }
    EXPECT_EQ(detection.rig.source, "node names (" + name + ")");
    EXPECT_EQ(node_name(detection.rig.left_eye.node), profile["left_eye"].get<std::string>())
        << name;
    EXPECT_EQ(node_name(detection.rig.right_eye.node), profile["right_eye"].get<std::string>())
        << name;
    EXPECT_EQ(node_name(detection.rig.head.node), profile["head"].get<std::string>()) << name;
    if (profile.contains("neck")) {
      ASSERT_TRUE(detection.rig.neck.has_value()) << name;
      EXPECT_EQ(node_name(detection.rig.neck->node), profile["neck"].get<std::string>()) << name;
    }
  }
}

}  // namespace
}  // namespace gazebake
