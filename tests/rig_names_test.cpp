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

// Bones named after a prefix the table does not know ("mixamorig_Head", as
// re-exports write Mixamo's "mixamorig:Head"; "CC_Base_L_Eye"; "Bip01 Head")
// answer to the table by the name after the prefix; a profile's "prefix:" name
// also matches written with '_', so a re-exported Mixamo rig is still Mixamo;
// a whole name that matches wins over one after a prefix.
TEST(RigNames, NamesAfterAPrefixAnswerToTheTable) {
  struct Case {
    std::vector<std::string> nodes;
    std::string left, right, head, neck, source;
  };
  const std::vector<Case> cases = {
      {{"mixamorig_Head", "mixamorig_LeftEye", "mixamorig_RightEye", "mixamorig_Neck"},
       "mixamorig_LeftEye",
       "mixamorig_RightEye",
       "mixamorig_Head",
       "mixamorig_Neck",
       "node names (Mixamo)"},
      {{"CC_Base_Head", "CC_Base_L_Eye", "CC_Base_R_Eye", "CC_Base_Neck"},
       "CC_Base_L_Eye",
       "CC_Base_R_Eye",
       "CC_Base_Head",
       "CC_Base_Neck",
       ""},
      {{"Bip01 Head", "Bip01 L Eye", "Bip01 R Eye", "Bip01 Neck"},
       "Bip01 L Eye",
       "Bip01 R Eye",
       "Bip01 Head",
       "Bip01 Neck",
       ""},
      {{"Hair_Head", "Head", "Eye_L", "Eye_R"}, "Eye_L", "Eye_R", "Head", "", ""},
  };
  for (const Case& c : cases) {
    const TempDir dir;
    auto character = io::LoadGltfCharacter(CharacterWithNodes(dir, c.nodes, c.left, c.right));
    ASSERT_TRUE(character.ok()) << character.status().message();
    const io::RigDetection detection = io::DetectRig(character.value());
    auto name = [&](int node) {
      return node < 0 ? std::string() : character.value().nodes[size_t(node)].name;
    };
    const std::string where = json(c.nodes).dump();
    EXPECT_EQ(name(detection.rig.left_eye.node), c.left) << where;
    EXPECT_EQ(name(detection.rig.right_eye.node), c.right) << where;
    EXPECT_EQ(name(detection.rig.head.node), c.head) << where;
    EXPECT_EQ(detection.rig.neck ? name(detection.rig.neck->node) : "", c.neck) << where;
    if (!c.source.empty()) {
      EXPECT_EQ(detection.rig.source, c.source) << where;
    }
  }
}

// The add-on finds the same bones by name as the C++ detector (both read
// rig_names.json; each normalises names its own way), on names with Unicode
// letters and digits, separators, prefixes and case. tests/addon/rig_answers.py
// runs the add-on's bpy-free core on the same lists.
TEST(RigNames, TheAddOnAndTheBakerFindTheSameBonesByName) {
  const std::vector<std::vector<std::string>> cases = {
      // Unicode beside ASCII: only the ASCII letters and digits count.
      {"Head_\u00e4", "Eye_L_\u00e4", "Eye_R_\u00e4", "Neck"},
      {"\u0130Head", "\u0130Eye.L", "\u0130Eye.R"},                 // Turkish capital I with dot
      {"\uff28\uff45\uff41\uff44", "Head", "LeftEye", "RightEye"},  // fullwidth "Head" first
      {"Kopf", "Auge_L", "Auge_R", "\u0394Head", "Eye\u2160L", "Eye\u2160R"},  // roman numeral
      {"Head\u0663", "LeftEye\u00df", "RightEye\u00df"},  // Arabic-Indic digit, sharp s
      // Separators, prefixes and case.
      {"prefix:sub:Eye.L", "prefix:sub:Eye.R", "HEAD", "neck-01", "Spine_02"},
      {"mixamorig:Head", "mixamorig:LeftEye", "mixamorig:RightEye", "mixamorig:Neck",
       "mixamorig:Spine2"},
      {"DEF-head", "DEF-eye.L", "DEF-eye.R", "DEF-neck"},
      {"J_Bip_C_Head", "J_Adj_L_FaceEye", "J_Adj_R_FaceEye", "J_Bip_C_Neck", "J_Bip_C_Chest"},
      {"head", "eye.l", "EYE.R", "eye_l"},  // two spellings of one eye: the first wins
      // Names after a prefix: re-exported Mixamo, Character Creator, 3ds Max Biped.
      {"mixamorig_Head", "mixamorig_LeftEye", "mixamorig_RightEye", "mixamorig_Neck",
       "mixamorig_Spine2"},
      {"mixamorig1_Head", "mixamorig1_LeftEye", "mixamorig1_RightEye", "mixamorig1_Neck"},
      {"CC_Base_Head", "CC_Base_L_Eye", "CC_Base_R_Eye", "CC_Base_NeckTwist01"},
      {"Bip01 Head", "Bip01 L Eye", "Bip01 R Eye", "Bip01 Neck", "Bip01 Spine2"},
      {"Hair_Head", "Head", "Eye_L", "Eye_R"},  // a whole name wins over one after a prefix
  };
  const TempDir dir;
  dir.Write("cases.json", json(cases).dump());
  const testing::CliResult python =
      testing::RunShell("python3 '" + SourcePath("tests/addon/rig_answers.py") + "' '" +
                        dir.Path("cases.json") + "'");
  ASSERT_EQ(python.exit_code, 0) << python.out;
  const json answers = json::parse(python.out.substr(python.out.rfind("\n[") + 1));
  ASSERT_EQ(answers.size(), cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    // The same names as glTF nodes, in the same order, eyes apart (the
    // detector reads positions too), all below one root.
    json nodes = json::array({{{"name", "Root"}, {"children", json::array()}}});
    for (size_t n = 0; n < cases[i].size(); ++n) {
      nodes[0]["children"].push_back(nodes.size());
      nodes.push_back({{"name", cases[i][n]}, {"translation", {0.01 * double(n), 1.5, 0.0}}});
    }
    dir.Write("rig.gltf", json{{"asset", {{"version", "2.0"}}},
                               {"scene", 0},
                               {"scenes", {{{"nodes", {0}}}}},
                               {"nodes", nodes}}
                              .dump());
    auto character = io::LoadGltfCharacter(dir.Path("rig.gltf"));
    ASSERT_TRUE(character.ok()) << character.status().message();
    const io::RigDetection detection = io::DetectRig(character.value());
    const io::Rig& rig = detection.rig;
    auto name = [&](int node) {
      return node < 0 ? std::string() : character.value().nodes[size_t(node)].name;
    };
    const json& bones = answers[i]["bones"];
    const std::string where = "case " + std::to_string(i) + ": " + json(cases[i]).dump();
    EXPECT_EQ(name(rig.left_eye.node), bones["left_eye"]) << where;
    EXPECT_EQ(name(rig.right_eye.node), bones["right_eye"]) << where;
    EXPECT_EQ(name(rig.head.node), bones["head"]) << where;
    EXPECT_EQ(rig.neck ? name(rig.neck->node) : "", bones["neck"]) << where;
    EXPECT_EQ(rig.torso ? name(rig.torso->node) : "", bones["torso"]) << where;
    // A known rig is named in the source ("node names (Mixamo)"); generic names are not.
    const std::string rig_name = answers[i]["rig"];
    if (rig_name.empty()) {
      EXPECT_EQ(rig.source.find('('), std::string::npos) << where << ": " << rig.source;
    } else {
      EXPECT_EQ(rig.source, "node names (" + rig_name + ")") << where;
    }
  }
}

}  // namespace
}  // namespace gazebake
