// The one translation unit that compiles tinygltf. Images are never decoded
// (gazebake does not touch them), so stb_image is left out.
#define TINYGLTF_IMPLEMENTATION
#include "tinygltf_support.h"

#include <filesystem>

namespace gazebake::io {
namespace {

bool KeepImageUndecoded(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                        const unsigned char*, int, void*) {
  return true;
}

}  // namespace

Result<tinygltf::Model> LoadTinyGltf(const std::string& bytes, const std::string& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(KeepImageUndecoded, nullptr);
  tinygltf::Model model;
  std::string error;
  std::string warning;
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  const bool glb = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  const bool loaded =
      glb ? loader.LoadBinaryFromMemory(&model, &error, &warning,
                                        reinterpret_cast<const unsigned char*>(bytes.data()),
                                        static_cast<unsigned int>(bytes.size()), base_dir)
          : loader.LoadASCIIFromString(&model, &error, &warning, bytes.data(),
                                       static_cast<unsigned int>(bytes.size()), base_dir);
  if (!loaded) {
    return Status::Error(path + ": not a valid glTF file: " + error.substr(0, error.find('\n')));
  }
  return model;
}

NodeTrs NodeRestTrs(const tinygltf::Node& node) {
  NodeTrs trs;
  if (node.translation.size() == 3) {
    trs.translation = Vec3(node.translation[0], node.translation[1], node.translation[2]);
  }
  if (node.rotation.size() == 4) {
    trs.rotation =
        Quat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized();
  }
  if (node.scale.size() == 3) trs.scale = Vec3(node.scale[0], node.scale[1], node.scale[2]);
  return trs;
}

Eigen::Affine3d NodeLocalTransform(const tinygltf::Node& node, const NodeTrs* trs) {
  Eigen::Affine3d transform = Eigen::Affine3d::Identity();
  if (node.matrix.size() == 16) {
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
      for (int c = 0; c < 4; ++c) m(r, c) = node.matrix[size_t(c * 4 + r)];
    }
    transform.matrix() = m;
    return transform;
  }
  const NodeTrs rest = trs ? *trs : NodeRestTrs(node);
  transform.translate(rest.translation);
  transform.rotate(rest.rotation.normalized());
  transform.scale(rest.scale);
  return transform;
}

}  // namespace gazebake::io
