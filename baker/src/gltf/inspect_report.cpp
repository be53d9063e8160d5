#include <sstream>

#include "gazebake_io/gltf_animation_writer.h"
#include "gazebake_io/rig.h"
#include "gltf/character_support.h"

namespace gazebake::io {

std::string InspectReport(const GltfCharacter& character, const RigDetection& detection) {
  std::ostringstream out;
  const Rig& rig = detection.rig;
  out << character.path << ": " << (character.is_glb ? "GLB" : "glTF") << ", "
      << character.nodes.size() << " nodes, " << character.meshes.size() << " meshes, "
      << character.animation_names.size() << " animations\n";
  for (size_t i = 0; i < character.animation_names.size(); ++i) {
    const std::string& name = character.animation_names[i];
    out << "  animation: " << (name.empty() ? "(unnamed #" + std::to_string(i) + ")" : name)
        << "\n";
  }
  out << "rig found from: " << rig.source << "\n";
  // Each part says where it came from: a rig file adds to detection, so a
  // part can come from either.
  auto describe = [&](const char* what, int node, const std::string& source) {
    out << "  " << what << ": ";
    if (node < 0 && rig.gaze_origin) {
      const Vec3& o = *rig.gaze_origin;
      out << "no node: moved by shapes, aiming from (" << o.x() << ", " << o.y() << ", " << o.z()
          << ")" << SourceSuffix(source) << "\n";
      return;
    }
    if (node < 0) {
      out << "MISSING\n";
      return;
    }
    const Vec3& p = character.nodes[size_t(node)].rest_position;
    out << NodeLabel(character, node) << " at (" << p.x() << ", " << p.y() << ", " << p.z() << ")"
        << SourceSuffix(source) << "\n";
  };
  if (rig.head_carries_gaze) {
    const Vec3& o = *rig.gaze_origin;
    out << "  eyes: none: the head carries the gaze, aimed from (" << o.x() << ", " << o.y() << ", "
        << o.z() << ")" << SourceSuffix(rig.from.gaze_origin) << "\n";
  } else {
    describe("left eye", rig.left_eye.node, rig.from.left_eye);
    describe("right eye", rig.right_eye.node, rig.from.right_eye);
  }
  describe("head", rig.head.node, rig.from.head);
  if (rig.look_at_origin) {
    const Vec3& o = *rig.look_at_origin;
    out << "  lookAt origin: (" << o.x() << ", " << o.y() << ", " << o.z()
        << "): a .vrma aims from here" << SourceSuffix(rig.from.look_at_origin) << "\n";
  }
  if (rig.neck) {
    describe("neck", rig.neck->node, rig.from.neck);
    out << "    takes " << rig.neck_share << " of the head's rotation\n";
  }
  if (rig.torso) {
    describe("torso", rig.torso->node, rig.from.torso);
    out << "    turns for models whose torso turns (natural)\n";
  }
  out << "  body forward: (" << rig.body_forward.x() << ", " << rig.body_forward.y() << ", "
      << rig.body_forward.z() << ")" << SourceSuffix(rig.from.facing) << "\n";
  for (const auto& [what, binds] :
       {std::pair<const char*, const std::vector<BlinkBind>*>{"blink", &rig.blinks},
        {"lids up", &rig.lid_up},
        {"lids down", &rig.lid_down}}) {
    for (const BlinkBind& bind : *binds) {
      const GltfMeshInfo& mesh = character.meshes[size_t(character.nodes[size_t(bind.node)].mesh)];
      const std::string target_name = size_t(bind.target) < mesh.target_names.size()
                                          ? " '" + mesh.target_names[size_t(bind.target)] + "'"
                                          : "";
      out << "  " << what << ": " << NodeLabel(character, bind.node) << " morph target "
          << bind.target << target_name << " weight " << bind.weight
          << SourceSuffix(std::string(what) == "blink" ? rig.from.blink : rig.from.lids) << "\n";
    }
  }
  for (const LookShape& shape : rig.look_shapes) {
    const BlinkBind& bind = shape.bind;
    const GltfMeshInfo& mesh = character.meshes[size_t(character.nodes[size_t(bind.node)].mesh)];
    const std::string target_name = size_t(bind.target) < mesh.target_names.size()
                                        ? " '" + mesh.target_names[size_t(bind.target)] + "'"
                                        : "";
    const char* direction = shape.direction == LookDirection::kLeft    ? "left"
                            : shape.direction == LookDirection::kRight ? "right"
                            : shape.direction == LookDirection::kUp    ? "up"
                                                                       : "down";
    const char* eye = shape.eye == LookEye::kBoth   ? "the gaze"
                      : shape.eye == LookEye::kLeft ? "the left eye"
                                                    : "the right eye";
    out << "  eye shape: " << NodeLabel(character, bind.node) << " morph target " << bind.target
        << target_name << ": " << eye << " looking " << direction << ", "
        << shape.output_scale * bind.weight << " at " << shape.input_max_deg << " degrees"
        << SourceSuffix(rig.from.look_shapes) << "\n";
  }
  if (!rig.lid_up.empty() || !rig.lid_down.empty()) {
    out << "    the lids' morphs reach full weight at " << rig.lid_range_deg << " degrees\n";
  }
  for (const std::string& note : detection.notes) out << "note: " << note << "\n";
  std::vector<int> driven = {rig.head.node};
  if (rig.left_eye.node >= 0) driven.push_back(rig.left_eye.node);
  if (rig.right_eye.node >= 0) driven.push_back(rig.right_eye.node);
  if (rig.neck) driven.push_back(rig.neck->node);
  if (rig.torso) driven.push_back(rig.torso->node);
  for (int node : driven) {
    if (node < 0 || character.nodes[size_t(node)].matrix.empty()) continue;
    const Result<NodeTrs> trs = DecomposeNodeMatrix(character, node);
    if (trs.ok()) {
      out << "note: " << NodeLabel(character, node)
          << " has a matrix: a bake writes it as translation, rotation and scale\n";
    } else {
      out << "problem: " << trs.status().message() << "\n";
    }
  }
  if (!detection.missing.empty()) {
    out << "missing: ";
    for (size_t i = 0; i < detection.missing.size(); ++i) {
      out << (i ? ", " : "") << detection.missing[i];
    }
    out << ". Map them in a rig file (--rig; see docs/characters.md).\n";
  }
  return out.str();
}

}  // namespace gazebake::io
