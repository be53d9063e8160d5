// The one translation unit that compiles tinygltf. Images are never decoded
// (gazebake does not touch them), so stb_image is left out.
#define TINYGLTF_IMPLEMENTATION
#include "support/tinygltf_support.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string_view>

#include "gazebake/limits.h"
#include "gazebake_io/file_io.h"
#include "gltf/glb_container.h"
#include "support/gltf_extensions.h"
#include "support/gltf_version.h"
#include "support/json_depth.h"

namespace gazebake::io {
namespace {

bool KeepImageUndecoded(tinygltf::Image*, const int, std::string*, std::string*, int, int,
                        const unsigned char*, int, void*) {
  return true;
}

struct ContainedFiles {
  std::filesystem::path folder;
  OutsideUris outside = OutsideUris::kRefused;
};

bool ContainedFileExists(const std::string& file, void* user_data) {
  const auto* contained = static_cast<const ContainedFiles*>(user_data);
  std::error_code error;
  return (contained->outside == OutsideUris::kAllowed ||
          IsInsideFolder(file, contained->folder.string())) &&
         std::filesystem::is_regular_file(file, error);
}

std::string UnexpandedPath(const std::string& path, void*) { return path; }

bool ReadContainedFile(std::vector<unsigned char>* out, std::string* error, const std::string& file,
                       void*) {
  Result<std::string> bytes = ReadTextFile(file);
  if (!bytes.ok()) {
    if (error) *error = bytes.status().message();
    return false;
  }
  out->assign(bytes.value().begin(), bytes.value().end());
  return true;
}

bool WriteNoFile(std::string* error, const std::string&, const std::vector<unsigned char>&, void*) {
  if (error) *error = "gazebake writes no file through tinygltf";
  return false;
}

// "accessors[3].bufferView" and friends, for messages.
std::string Field(const char* array, size_t index, const std::string& member) {
  return std::string(array) + "[" + std::to_string(index) + "]" +
         (member.empty() ? "" : "." + member);
}

// Checks every index, count and size that gazebake or tinygltf's users may
// follow, so that no reader can run past an array or a buffer: tinygltf leaves
// most of them unchecked.
class ModelChecker {
 public:
  ModelChecker(const tinygltf::Model& model, const std::string& path,
               const std::vector<size_t>& fallback_lengths)
      : model_(model), path_(path), fallback_lengths_(fallback_lengths) {}

  Status Run() {
    if (Status s = Buffers(); !s.ok()) return s;
    if (Status s = BufferViews(); !s.ok()) return s;
    if (Status s = Accessors(); !s.ok()) return s;
    if (Status s = Meshes(); !s.ok()) return s;
    if (Status s = Nodes(); !s.ok()) return s;
    if (Status s = Hierarchy(); !s.ok()) return s;
    if (Status s = Skins(); !s.ok()) return s;
    if (Status s = Animations(); !s.ok()) return s;
    if (Status s = Scenes(); !s.ok()) return s;
    return Textures();
  }

 private:
  Status Error(const std::string& field, const std::string& what) const {
    return Status::Error(path_ + ": " + field + ": " + what);
  }
  // `index` must name one of `count` items (or be absent, -1, when optional).
  Status Index(const std::string& field, int index, size_t count, bool optional) const {
    if (optional && index == -1) return Status::Ok();
    if (index < 0 || size_t(index) >= count) {
      return Error(field, std::to_string(index) + " is out of range (the file has " +
                              std::to_string(count) + ")");
    }
    return Status::Ok();
  }

  // A meshopt fallback buffer has no bytes by design: its byteLength is what
  // its buffer views are checked against.
  bool IsFallback(size_t buffer) const {
    return buffer < fallback_lengths_.size() && fallback_lengths_[buffer] != 0;
  }
  size_t BufferSize(size_t buffer) const {
    return IsFallback(buffer) ? fallback_lengths_[buffer] : model_.buffers[buffer].data.size();
  }

  Status Buffers() const {
    for (size_t i = 0; i < model_.buffers.size(); ++i) {
      if (model_.buffers[i].data.empty() && !IsFallback(i)) {
        return Error(Field("buffers", i, "byteLength"), "the buffer is empty (minimum 1 byte)");
      }
    }
    return Status::Ok();
  }

  Status BufferViews() const {
    for (size_t i = 0; i < model_.bufferViews.size(); ++i) {
      const tinygltf::BufferView& view = model_.bufferViews[i];
      if (Status s =
              Index(Field("bufferViews", i, "buffer"), view.buffer, model_.buffers.size(), false);
          !s.ok())
        return s;
      const size_t size = BufferSize(size_t(view.buffer));
      if (view.byteLength == 0) return Error(Field("bufferViews", i, "byteLength"), "is 0");
      if (view.byteOffset > size || view.byteLength > size - view.byteOffset) {
        return Error(Field("bufferViews", i, "byteLength"), "runs past the end of buffer " +
                                                                std::to_string(view.buffer) + " (" +
                                                                std::to_string(size) + " bytes)");
      }
      if (view.byteStride != 0 &&
          (view.byteStride < 4 || view.byteStride > 252 || view.byteStride % 4 != 0)) {
        return Error(Field("bufferViews", i, "byteStride"), "must be 4 to 252, a multiple of 4");
      }
      if (Status s = MeshoptSource(i); !s.ok()) return s;
    }
    return Status::Ok();
  }

  // EXT_meshopt_compression: the compressed bytes lie within a buffer that has
  // them; a view on a fallback buffer has nothing else to be read from.
  Status MeshoptSource(size_t i) const {
    const tinygltf::BufferView& view = model_.bufferViews[i];
    const auto extension = view.extensions.find("EXT_meshopt_compression");
    if (extension == view.extensions.end()) {
      if (IsFallback(size_t(view.buffer))) {
        return Error(Field("bufferViews", i, "buffer"),
                     "is an EXT_meshopt_compression fallback buffer (no data), but the view has "
                     "no EXT_meshopt_compression source");
      }
      return Status::Ok();
    }
    const std::string field = Field("bufferViews", i, "extensions.EXT_meshopt_compression");
    const tinygltf::Value& source = extension->second;
    auto integer = [&](const char* key) -> int64_t {
      if (!source.IsObject() || !source.Has(key)) return -1;
      const tinygltf::Value& value = source.Get(key);
      if (value.IsInt()) return value.Get<int>();
      // tinygltf keeps integers beyond int as real numbers.
      if (value.IsReal() && value.Get<double>() >= 0 && value.Get<double>() < 9.0e15 &&
          std::floor(value.Get<double>()) == value.Get<double>()) {
        return static_cast<int64_t>(value.Get<double>());
      }
      return -1;
    };
    const int64_t buffer = integer("buffer");
    if (buffer < 0 || size_t(buffer) >= model_.buffers.size()) {
      return Error(field + ".buffer", "missing or out of range (the file has " +
                                          std::to_string(model_.buffers.size()) + " buffers)");
    }
    if (IsFallback(size_t(buffer))) {
      return Error(field + ".buffer", "is a fallback buffer, which holds no data");
    }
    const int64_t offset = source.Has("byteOffset") ? integer("byteOffset") : 0;
    const int64_t length = integer("byteLength");
    const size_t size = model_.buffers[size_t(buffer)].data.size();
    if (offset < 0 || length <= 0 || size_t(offset) > size ||
        size_t(length) > size - size_t(offset)) {
      return Error(field + ".byteLength", "missing, or runs past the end of buffer " +
                                              std::to_string(buffer) + " (" + std::to_string(size) +
                                              " bytes)");
    }
    return Status::Ok();
  }

  // `count` elements of `element` bytes each, `stride` apart, from `offset` in view `v`.
  Status Fits(const std::string& field, int v, size_t offset, size_t count, size_t element,
              size_t stride) const {
    const tinygltf::BufferView& view = model_.bufferViews[size_t(v)];
    if (count == 0) return Status::Ok();
    // Overflow-free: (count - 1) * stride + element <= byteLength - offset.
    if (offset > view.byteLength || element > view.byteLength - offset ||
        (count - 1) > (view.byteLength - offset - element) / std::max<size_t>(stride, 1)) {
      return Error(field, "runs past the end of bufferView " + std::to_string(v) + " (" +
                              std::to_string(view.byteLength) + " bytes)");
    }
    return Status::Ok();
  }

  Status Accessors() const {
    for (size_t i = 0; i < model_.accessors.size(); ++i) {
      const tinygltf::Accessor& accessor = model_.accessors[i];
      const int components = tinygltf::GetNumComponentsInType(uint32_t(accessor.type));
      const int component_size =
          tinygltf::GetComponentSizeInBytes(uint32_t(accessor.componentType));
      if (components <= 0) return Error(Field("accessors", i, "type"), "unknown type");
      if (component_size <= 0) {
        return Error(Field("accessors", i, "componentType"), "unknown component type");
      }
      if (accessor.count == 0) return Error(Field("accessors", i, "count"), "is 0");
      if (Status s = Index(Field("accessors", i, "bufferView"), accessor.bufferView,
                           model_.bufferViews.size(), true);
          !s.ok())
        return s;
      const size_t element = size_t(components) * size_t(component_size);
      if (accessor.bufferView >= 0) {
        const tinygltf::BufferView& view = model_.bufferViews[size_t(accessor.bufferView)];
        const size_t stride = view.byteStride != 0 ? view.byteStride : element;
        if (Status s = Fits(Field("accessors", i, "count"), accessor.bufferView,
                            accessor.byteOffset, accessor.count, element, stride);
            !s.ok())
          return s;
      }
      if (accessor.sparse.isSparse) {
        const auto& sparse = accessor.sparse;
        const std::string field = Field("accessors", i, "sparse");
        if (sparse.count <= 0 || size_t(sparse.count) > accessor.count) {
          return Error(field + ".count", "must be 1 to the accessor's count");
        }
        if (Status s = Index(field + ".indices.bufferView", sparse.indices.bufferView,
                             model_.bufferViews.size(), false);
            !s.ok())
          return s;
        if (Status s = Index(field + ".values.bufferView", sparse.values.bufferView,
                             model_.bufferViews.size(), false);
            !s.ok())
          return s;
        const int index_size =
            tinygltf::GetComponentSizeInBytes(uint32_t(sparse.indices.componentType));
        if (index_size <= 0 || sparse.indices.byteOffset < 0 || sparse.values.byteOffset < 0) {
          return Error(field + ".indices", "bad component type or offset");
        }
        if (Status s = Fits(field + ".indices", sparse.indices.bufferView,
                            size_t(sparse.indices.byteOffset), size_t(sparse.count),
                            size_t(index_size), size_t(index_size));
            !s.ok())
          return s;
        if (Status s =
                Fits(field + ".values", sparse.values.bufferView, size_t(sparse.values.byteOffset),
                     size_t(sparse.count), element, element);
            !s.ok())
          return s;
      }
    }
    return Status::Ok();
  }

  Status Meshes() const {
    for (size_t m = 0; m < model_.meshes.size(); ++m) {
      const tinygltf::Mesh& mesh = model_.meshes[m];
      size_t targets = 0;
      for (size_t p = 0; p < mesh.primitives.size(); ++p) {
        const tinygltf::Primitive& primitive = mesh.primitives[p];
        const std::string field = Field("meshes", m, "") + "." + Field("primitives", p, "");
        for (const auto& [name, accessor] : primitive.attributes) {
          if (Status s =
                  Index(field + ".attributes." + name, accessor, model_.accessors.size(), false);
              !s.ok())
            return s;
        }
        if (Status s = Index(field + ".indices", primitive.indices, model_.accessors.size(), true);
            !s.ok())
          return s;
        if (Status s =
                Index(field + ".material", primitive.material, model_.materials.size(), true);
            !s.ok())
          return s;
        for (size_t t = 0; t < primitive.targets.size(); ++t) {
          for (const auto& [name, accessor] : primitive.targets[t]) {
            if (Status s = Index(field + "." + Field("targets", t, name), accessor,
                                 model_.accessors.size(), false);
                !s.ok())
              return s;
          }
        }
        if (p > 0 && primitive.targets.size() != targets) {
          return Error(field + ".targets", "primitives of one mesh differ in morph target count");
        }
        targets = primitive.targets.size();
      }
      if (!mesh.weights.empty() && mesh.weights.size() != targets) {
        return Error(Field("meshes", m, "weights"), std::to_string(mesh.weights.size()) +
                                                        " weights for " + std::to_string(targets) +
                                                        " morph targets");
      }
      for (double w : mesh.weights) {
        if (!std::isfinite(w)) return Error(Field("meshes", m, "weights"), "not finite");
      }
    }
    return Status::Ok();
  }

  Status Nodes() const {
    for (size_t n = 0; n < model_.nodes.size(); ++n) {
      const tinygltf::Node& node = model_.nodes[n];
      if (Status s = Index(Field("nodes", n, "mesh"), node.mesh, model_.meshes.size(), true);
          !s.ok())
        return s;
      if (Status s = Index(Field("nodes", n, "skin"), node.skin, model_.skins.size(), true);
          !s.ok())
        return s;
      if (Status s = Index(Field("nodes", n, "camera"), node.camera, model_.cameras.size(), true);
          !s.ok())
        return s;
      for (size_t c = 0; c < node.children.size(); ++c) {
        if (Status s = Index(Field("nodes", n, "children[" + std::to_string(c) + "]"),
                             node.children[c], model_.nodes.size(), false);
            !s.ok())
          return s;
      }
      auto finite = [](const std::vector<double>& values) {
        return std::all_of(values.begin(), values.end(), [](double v) { return std::isfinite(v); });
      };
      if (!finite(node.matrix) || !finite(node.translation) || !finite(node.rotation) ||
          !finite(node.scale) || !finite(node.weights)) {
        return Error(Field("nodes", n, ""), "a transform or weight is not a finite number");
      }
      if (!node.matrix.empty() && node.matrix.size() != 16) {
        return Error(Field("nodes", n, "matrix"), "expected 16 numbers");
      }
      if (!node.translation.empty() && node.translation.size() != 3) {
        return Error(Field("nodes", n, "translation"), "expected 3 numbers");
      }
      if (!node.scale.empty() && node.scale.size() != 3) {
        return Error(Field("nodes", n, "scale"), "expected 3 numbers");
      }
      if (!node.rotation.empty()) {
        if (node.rotation.size() != 4) {
          return Error(Field("nodes", n, "rotation"), "expected 4 numbers [x, y, z, w]");
        }
        const double norm =
            std::sqrt(node.rotation[0] * node.rotation[0] + node.rotation[1] * node.rotation[1] +
                      node.rotation[2] * node.rotation[2] + node.rotation[3] * node.rotation[3]);
        if (std::fabs(norm - 1.0) > 1e-3) {
          return Error(Field("nodes", n, "rotation"),
                       "not a unit quaternion (length " + std::to_string(norm) + ")");
        }
      }
      for (double v : node.translation) {
        if (std::fabs(v) > kMaxCoordinateM) {
          return Error(Field("nodes", n, "translation"), "farther than 10 km from the origin");
        }
      }
      if (!node.weights.empty() && node.mesh >= 0) {
        const tinygltf::Mesh& mesh = model_.meshes[size_t(node.mesh)];
        const size_t targets = mesh.primitives.empty() ? 0 : mesh.primitives[0].targets.size();
        if (node.weights.size() != targets) {
          return Error(Field("nodes", n, "weights"), std::to_string(node.weights.size()) +
                                                         " weights for " + std::to_string(targets) +
                                                         " morph targets");
        }
      }
    }
    return Status::Ok();
  }

  // Every node has at most one parent and no node is its own ancestor, so
  // readers may walk parents (NodeParents) without guards.
  Status Hierarchy() const {
    std::vector<int> parent(model_.nodes.size(), -1);
    for (size_t n = 0; n < model_.nodes.size(); ++n) {
      for (int child : model_.nodes[n].children) {
        if (parent[size_t(child)] != -1) {
          return Status::Error(path_ + ": node " + std::to_string(child) + " has two parents");
        }
        parent[size_t(child)] = static_cast<int>(n);
      }
    }
    // Walk up from each node, marking the walk; meeting the walk again is a cycle.
    // Each node is walked once (done), so the check is linear, however deep.
    std::vector<char> state(model_.nodes.size(), 0);  // 0 new, 1 on this walk, 2 done
    std::vector<int> walk;
    for (size_t start = 0; start < model_.nodes.size(); ++start) {
      walk.clear();
      int n = static_cast<int>(start);
      while (n >= 0 && state[size_t(n)] == 0) {
        state[size_t(n)] = 1;
        walk.push_back(n);
        n = parent[size_t(n)];
      }
      if (n >= 0 && state[size_t(n)] == 1) {
        return Status::Error(path_ + ": the node hierarchy has a cycle at node " +
                             std::to_string(start));
      }
      for (int w : walk) state[size_t(w)] = 2;
    }
    return Status::Ok();
  }

  Status Skins() const {
    for (size_t k = 0; k < model_.skins.size(); ++k) {
      const tinygltf::Skin& skin = model_.skins[k];
      for (size_t j = 0; j < skin.joints.size(); ++j) {
        if (Status s = Index(Field("skins", k, "joints[" + std::to_string(j) + "]"), skin.joints[j],
                             model_.nodes.size(), false);
            !s.ok())
          return s;
      }
      if (Status s = Index(Field("skins", k, "skeleton"), skin.skeleton, model_.nodes.size(), true);
          !s.ok())
        return s;
      if (Status s = Index(Field("skins", k, "inverseBindMatrices"), skin.inverseBindMatrices,
                           model_.accessors.size(), true);
          !s.ok())
        return s;
    }
    return Status::Ok();
  }

  Status Animations() const {
    for (size_t a = 0; a < model_.animations.size(); ++a) {
      const tinygltf::Animation& animation = model_.animations[a];
      const std::string field = Field("animations", a, "");
      for (size_t c = 0; c < animation.channels.size(); ++c) {
        const tinygltf::AnimationChannel& channel = animation.channels[c];
        if (Status s = Index(field + "." + Field("channels", c, "sampler"), channel.sampler,
                             animation.samplers.size(), false);
            !s.ok())
          return s;
        // A channel without a node is allowed when an extension targets something else.
        if (Status s = Index(field + "." + Field("channels", c, "target.node"), channel.target_node,
                             model_.nodes.size(), true);
            !s.ok())
          return s;
      }
      for (size_t k = 0; k < animation.samplers.size(); ++k) {
        const tinygltf::AnimationSampler& sampler = animation.samplers[k];
        if (Status s = Index(field + "." + Field("samplers", k, "input"), sampler.input,
                             model_.accessors.size(), false);
            !s.ok())
          return s;
        if (Status s = Index(field + "." + Field("samplers", k, "output"), sampler.output,
                             model_.accessors.size(), false);
            !s.ok())
          return s;
        const std::string& interpolation = sampler.interpolation;
        if (!interpolation.empty() && interpolation != "LINEAR" && interpolation != "STEP" &&
            interpolation != "CUBICSPLINE") {
          return Error(field + "." + Field("samplers", k, "interpolation"),
                       "unknown interpolation '" + interpolation + "'");
        }
      }
    }
    return Status::Ok();
  }

  Status Scenes() const {
    for (size_t i = 0; i < model_.scenes.size(); ++i) {
      for (size_t n = 0; n < model_.scenes[i].nodes.size(); ++n) {
        if (Status s = Index(Field("scenes", i, "nodes[" + std::to_string(n) + "]"),
                             model_.scenes[i].nodes[n], model_.nodes.size(), false);
            !s.ok())
          return s;
      }
    }
    if (model_.defaultScene != -1) {
      return Index("scene", model_.defaultScene, model_.scenes.size(), false);
    }
    return Status::Ok();
  }

  Status Textures() const {
    for (size_t i = 0; i < model_.textures.size(); ++i) {
      if (Status s = Index(Field("textures", i, "source"), model_.textures[i].source,
                           model_.images.size(), true);
          !s.ok())
        return s;
      if (Status s = Index(Field("textures", i, "sampler"), model_.textures[i].sampler,
                           model_.samplers.size(), true);
          !s.ok())
        return s;
    }
    for (size_t i = 0; i < model_.images.size(); ++i) {
      if (Status s = Index(Field("images", i, "bufferView"), model_.images[i].bufferView,
                           model_.bufferViews.size(), true);
          !s.ok())
        return s;
    }
    return Status::Ok();
  }

  const tinygltf::Model& model_;
  const std::string& path_;
  const std::vector<size_t>& fallback_lengths_;
};

// The JSON text of a .gltf file or of a GLB's first chunk (empty if there is none).
std::string_view GltfJsonText(const std::string& bytes, bool glb) {
  if (!glb) return bytes;
  if (bytes.size() < 20) return {};
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const size_t length =
      size_t(p[12]) | (size_t(p[13]) << 8) | (size_t(p[14]) << 16) | (size_t(p[15]) << 24);
  return std::string_view(bytes).substr(20, length);
}

// Compressed data gazebake passes through undecoded. tinygltf 2.7 cannot load
// two valid layouts: it reads an EXT_meshopt_compression fallback buffer (no
// uri and, by design, no bytes) from a GLB's BIN chunk and refuses its length,
// and it refuses a KHR_draco_mesh_compression primitive whose indices
// accessor has no buffer view. So it is handed a copy of the document in which
// each fallback buffer is one byte and those primitives have no indices; the
// loaded model then gets them back (fallback buffers empty, indices restored)
// and the checker measures views on a fallback buffer by its byteLength.
// Nothing here decodes geometry: gazebake reads none (eye centres are nodes).
struct UndecodedParts {
  std::vector<size_t> fallback_lengths;  // per buffer; 0: not a fallback buffer
  struct DracoIndices {
    size_t mesh;
    size_t primitive;
    int accessor;
  };
  std::vector<DracoIndices> draco_indices;
  std::optional<std::string> loadable_bytes;  // the copy, as a .gltf's text or a GLB
};

// A JSON integer index within [0, count), else -1.
int64_t IndexIn(const nlohmann::ordered_json& value, size_t count) {
  if (!value.is_number_integer()) return -1;
  if (value.is_number_unsigned()) {
    return value.get<uint64_t>() < count ? static_cast<int64_t>(value.get<uint64_t>()) : -1;
  }
  const int64_t index = value.get<int64_t>();
  return index >= 0 && uint64_t(index) < count ? index : -1;
}

Result<UndecodedParts> FindUndecodedParts(const std::string& bytes, bool glb,
                                          std::string_view json_text, const std::string& path) {
  UndecodedParts parts;
  if (json_text.find("EXT_meshopt_compression") == std::string_view::npos &&
      json_text.find("KHR_draco_mesh_compression") == std::string_view::npos) {
    return parts;
  }
  // (CheckJsonDepth bounded its nesting.) Malformed JSON: tinygltf's load says so.
  nlohmann::ordered_json copy =
      nlohmann::ordered_json::parse(json_text.begin(), json_text.end(), nullptr, false);
  if (copy.is_discarded() || !copy.is_object()) return parts;
  bool changed = false;
  if (copy.contains("buffers") && copy["buffers"].is_array()) {
    nlohmann::ordered_json& buffers = copy["buffers"];
    parts.fallback_lengths.assign(buffers.size(), 0);
    for (size_t i = 0; i < buffers.size(); ++i) {
      nlohmann::ordered_json& buffer = buffers[i];
      if (!IsMeshoptFallbackBuffer(buffer)) continue;
      const auto length = buffer.find("byteLength");
      // Never allocated: any length JSON numbers hold exactly will do.
      constexpr size_t kMaxFallbackBytes = size_t{1} << 53;
      if (length == buffer.end() || IndexIn(*length, kMaxFallbackBytes) <= 0) {
        return Status::Error(path + ": " + Field("buffers", i, "byteLength") +
                             ": expected a positive integer (an EXT_meshopt_compression "
                             "fallback buffer)");
      }
      parts.fallback_lengths[i] = length->get<size_t>();
      buffer["uri"] = "data:application/octet-stream;base64,AA==";
      buffer["byteLength"] = 1;
      changed = true;
    }
  }
  const size_t accessor_count =
      copy.contains("accessors") && copy["accessors"].is_array() ? copy["accessors"].size() : 0;
  const size_t view_count = copy.contains("bufferViews") && copy["bufferViews"].is_array()
                                ? copy["bufferViews"].size()
                                : 0;
  if (copy.contains("meshes") && copy["meshes"].is_array()) {
    for (size_t m = 0; m < copy["meshes"].size(); ++m) {
      nlohmann::ordered_json& mesh = copy["meshes"][m];
      if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) {
        continue;
      }
      for (size_t p = 0; p < mesh["primitives"].size(); ++p) {
        nlohmann::ordered_json& primitive = mesh["primitives"][p];
        if (!primitive.is_object() || !primitive.contains("extensions") ||
            !primitive["extensions"].is_object() ||
            !primitive["extensions"].contains("KHR_draco_mesh_compression")) {
          continue;
        }
        const std::string field = Field("meshes", m, "") + "." + Field("primitives", p, "");
        const nlohmann::ordered_json& draco = primitive["extensions"]["KHR_draco_mesh_compression"];
        if (!draco.is_object() || !draco.contains("bufferView") ||
            IndexIn(draco["bufferView"], view_count) < 0) {
          return Status::Error(path + ": " + field +
                               ".extensions.KHR_draco_mesh_compression.bufferView: missing or "
                               "out of range (the file has " +
                               std::to_string(view_count) + " buffer views)");
        }
        if (!primitive.contains("indices")) continue;
        const int64_t indices = IndexIn(primitive["indices"], accessor_count);
        if (indices < 0) {
          return Status::Error(path + ": " + field + ".indices: " + primitive["indices"].dump() +
                               " is out of range (the file has " + std::to_string(accessor_count) +
                               " accessors)");
        }
        parts.draco_indices.push_back({m, p, static_cast<int>(indices)});
        primitive.erase("indices");
        changed = true;
      }
    }
  }
  if (!changed) return parts;
  if (!glb) {
    parts.loadable_bytes = copy.dump();
    return parts;
  }
  Result<GlbChunks> chunks = ReadGlb(bytes, path);
  if (!chunks.ok()) return chunks.status();
  Result<std::string> rebuilt = WriteGlb(copy.dump(), chunks.value().bin, path);
  if (!rebuilt.ok()) return rebuilt.status();
  parts.loadable_bytes = std::move(rebuilt).value();
  return parts;
}

}  // namespace

namespace {

// RFC 3986 percent-decoding, as tinygltf decodes a URI before it opens the file.
std::string PercentDecoded(const std::string& uri) {
  std::string decoded;
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && hex(uri[i + 1]) >= 0 && hex(uri[i + 2]) >= 0) {
      decoded.push_back(static_cast<char>(hex(uri[i + 1]) * 16 + hex(uri[i + 2])));
      i += 2;
    } else {
      decoded.push_back(uri[i]);
    }
  }
  return decoded;
}

// Why a (decoded) external URI does not name a file inside `folder`, or "".
std::string OutsideReason(const std::string& decoded, const std::filesystem::path& folder,
                          OutsideUris outside) {
  namespace fs = std::filesystem;
  if (decoded.find('\0') != std::string::npos) return "holds a NUL byte";
  const size_t colon = decoded.find(':');
  if (colon != std::string::npos && decoded.find('/') > colon) {
    return "is not a relative file reference (it has a scheme)";
  }
  // (Not allowed by the flag either: glTF URIs are relative references, and
  // tinygltf resolves every one in the file's folder.)
  if (!decoded.empty() && decoded[0] == '/') return "is an absolute path";
  if (outside == OutsideUris::kAllowed) return "";
  for (const fs::path& part : fs::path(decoded)) {
    if (part == "..") return "leaves the file's folder (..)";
  }
  // A symbolic link inside the folder may still point out of it.
  if (!IsInsideFolder((folder / decoded).string(), folder.string())) {
    return "resolves outside the file's folder (a symbolic link)";
  }
  return "";
}

}  // namespace

std::vector<ExternalUri> ExternalUrisOf(const nlohmann::ordered_json& document) {
  std::vector<ExternalUri> uris;
  if (!document.is_object()) return uris;
  for (const char* array : {"buffers", "images"}) {
    const auto items = document.find(array);
    if (items == document.end() || !items->is_array()) continue;
    for (size_t i = 0; i < items->size(); ++i) {
      const nlohmann::ordered_json& item = (*items)[i];
      if (!item.is_object()) continue;
      const auto uri = item.find("uri");
      if (uri == item.end() || !uri->is_string()) continue;
      const std::string& text = uri->get_ref<const std::string&>();
      if (text.rfind("data:", 0) == 0) continue;
      uris.push_back({array, i, text});
    }
  }
  return uris;
}

std::filesystem::path ResourceFolderOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? std::filesystem::path(".") : parent;
}

Status CheckUrisContained(const nlohmann::ordered_json& document, const std::string& path,
                          OutsideUris outside) {
  const std::filesystem::path folder = ResourceFolderOf(path);
  for (const ExternalUri& external : ExternalUrisOf(document)) {
    const std::string decoded = PercentDecoded(external.uri);
    const std::string reason = OutsideReason(decoded, folder, outside);
    if (reason.empty()) continue;
    // The flag can let a file reference out of the folder; a scheme, an
    // absolute path or a NUL byte never.
    const bool flag_would_read = OutsideReason(decoded, folder, OutsideUris::kAllowed).empty();
    return Status::Error(path + ": " + Field(external.array, external.index, "uri") + ": '" +
                         external.uri + "' " + reason +
                         "; gazebake reads only files in the folder of the glTF file or below it "
                         "(copy the file there, " +
                         (flag_would_read ? "pack the character as a GLB, or pass "
                                            "--allow-outside-uris)"
                                          : "or pack the character as a GLB)"));
  }
  return Status::Ok();
}

Status ValidateTinyGltf(const tinygltf::Model& model, const std::string& path,
                        const std::vector<size_t>& fallback_lengths) {
  return ModelChecker(model, path, fallback_lengths).Run();
}

bool ViewHasBytes(const tinygltf::Model& model, int view) {
  const tinygltf::BufferView& buffer_view = model.bufferViews[size_t(view)];
  const tinygltf::Buffer& buffer = model.buffers[size_t(buffer_view.buffer)];
  return buffer_view.byteOffset <= buffer.data.size() &&
         buffer_view.byteLength <= buffer.data.size() - buffer_view.byteOffset;
}

std::vector<int> NodeParents(const tinygltf::Model& model) {
  std::vector<int> parent(model.nodes.size(), -1);
  for (size_t n = 0; n < model.nodes.size(); ++n) {
    for (int child : model.nodes[n].children) parent[size_t(child)] = static_cast<int>(n);
  }
  return parent;
}

namespace {

// CheckUrisContained on a document not yet parsed; one without a "uri" key
// (most GLBs) is not parsed again. Malformed JSON is tinygltf's to report.
Status CheckUrisContainedInText(std::string_view json_text, const std::string& path,
                                OutsideUris outside) {
  if (json_text.find("uri") == std::string_view::npos &&
      json_text.find("\\u") == std::string_view::npos) {
    return Status::Ok();
  }
  const nlohmann::ordered_json document =
      nlohmann::ordered_json::parse(json_text.begin(), json_text.end(), nullptr, false);
  if (document.is_discarded()) return Status::Ok();
  return CheckUrisContained(document, path, outside);
}

}  // namespace

std::vector<std::string> ExternalFilesOf(const std::string& path) {
  std::vector<std::string> files;
  std::string extension = std::filesystem::path(path).extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (extension != ".gltf" && extension != ".glb" && extension != ".vrm") return files;
  Result<std::string> bytes = ReadTextFile(path);
  if (!bytes.ok()) return files;
  const bool glb = bytes.value().size() >= 4 && bytes.value().compare(0, 4, "glTF") == 0;
  const std::string_view text = GltfJsonText(bytes.value(), glb);
  if (text.find("uri") == std::string_view::npos) return files;
  // Bounded first: nlohmann parses recursively (the loader reports the depth).
  if (!CheckJsonDepth(text, path).ok()) return files;
  const nlohmann::ordered_json document =
      nlohmann::ordered_json::parse(text.begin(), text.end(), nullptr, false);
  const std::filesystem::path folder = ResourceFolderOf(path);
  for (const ExternalUri& external : ExternalUrisOf(document)) {
    files.push_back((folder / PercentDecoded(external.uri)).string());
  }
  return files;
}

Result<tinygltf::Model> LoadTinyGltf(const std::string& bytes, const std::string& path,
                                     OutsideUris outside) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(KeepImageUndecoded, nullptr);
  // tinygltf's own file access, bounded: only files inside the folder (it also
  // looks in the working folder), read as gazebake reads (no FIFO, no device,
  // within kMaxInputBytes), never written.
  ContainedFiles contained{ResourceFolderOf(path), outside};
  loader.SetFsCallbacks(
      {&ContainedFileExists, &UnexpandedPath, &ReadContainedFile, &WriteNoFile, &contained});
  tinygltf::Model model;
  std::string error;
  std::string warning;
  const std::string base_dir = std::filesystem::path(path).parent_path().string();
  const bool glb = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  // tinygltf converts extras and extensions recursively: bound the nesting first.
  if (Status s = CheckJsonDepth(GltfJsonText(bytes, glb), path); !s.ok()) return s;
  if (bytes.size() > 0xFFFFFFFFull) return Status::Error(path + ": larger than 4 GiB");
  // (A character's ReadGlb checked it already; a glTF viewer comes here first.)
  if (glb) {
    if (Status s = CheckGlbVersion(bytes, path); !s.ok()) return s;
  }
  if (Status s = CheckUrisContainedInText(GltfJsonText(bytes, glb), path, outside); !s.ok())
    return s;
  Result<UndecodedParts> undecoded = FindUndecodedParts(bytes, glb, GltfJsonText(bytes, glb), path);
  if (!undecoded.ok()) return undecoded.status();
  const UndecodedParts& parts = undecoded.value();
  const std::string& loadable = parts.loadable_bytes ? *parts.loadable_bytes : bytes;
  bool loaded = false;
  try {
    loaded =
        glb ? loader.LoadBinaryFromMemory(&model, &error, &warning,
                                          reinterpret_cast<const unsigned char*>(loadable.data()),
                                          static_cast<unsigned int>(loadable.size()), base_dir)
            : loader.LoadASCIIFromString(&model, &error, &warning, loadable.data(),
                                         static_cast<unsigned int>(loadable.size()), base_dir);
  } catch (const std::exception& exception) {
    // tinygltf indexes some arrays with at() (e.g. an empty buffer's data).
    error = exception.what();
    loaded = false;
  }
  if (!loaded) {
    return Status::Error(path + ": not a valid glTF file: " + error.substr(0, error.find('\n')));
  }
  if (Status s = CheckGltfVersion(model.asset.version, model.asset.minVersion, path); !s.ok())
    return s;
  // The model as the file says it: fallback buffers without bytes, Draco
  // primitives with their indices.
  for (size_t i = 0; i < parts.fallback_lengths.size() && i < model.buffers.size(); ++i) {
    if (parts.fallback_lengths[i] == 0) continue;
    model.buffers[i].data.clear();
    model.buffers[i].data.shrink_to_fit();
    model.buffers[i].uri.clear();
  }
  for (const UndecodedParts::DracoIndices& draco : parts.draco_indices) {
    if (draco.mesh < model.meshes.size() &&
        draco.primitive < model.meshes[draco.mesh].primitives.size()) {
      model.meshes[draco.mesh].primitives[draco.primitive].indices = draco.accessor;
    }
  }
  if (Status s = ValidateTinyGltf(model, path, parts.fallback_lengths); !s.ok()) return s;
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
      for (int c = 0; c < 4; ++c) m(r, c) = node.matrix[size_t(c) * 4 + size_t(r)];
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
