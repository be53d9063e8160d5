#include "gltf/glb_container.h"

#include "support/gltf_version.h"

namespace gazebake::io {
namespace {

constexpr uint32_t kGlbMagic = 0x46546C67;  // "glTF"
constexpr uint32_t kChunkJson = 0x4E4F534A;
constexpr uint32_t kChunkBin = 0x004E4942;

uint32_t ReadU32(const uint8_t* p) {
  return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

void AppendU32(std::string& out, uint32_t value) {
  for (int i = 0; i < 4; ++i) out.push_back(static_cast<char>((value >> (8 * i)) & 0xFF));
}

}  // namespace

Result<GlbChunks> ReadGlb(const std::string& data, const std::string& path) {
  GlbChunks chunks;
  const auto* p = reinterpret_cast<const uint8_t*>(data.data());
  if (data.size() < 20 || ReadU32(p) != kGlbMagic) {
    return Status::Error(path + ": not a GLB file (no glTF binary header)");
  }
  if (Status s = CheckGlbVersion(data, path); !s.ok()) return s;
  const uint32_t total = ReadU32(p + 8);
  if (total > data.size()) {
    return Status::Error(path + ": truncated: the header says " + std::to_string(total) +
                         " bytes, the file has " + std::to_string(data.size()));
  }
  size_t offset = 12;
  bool first = true;
  while (offset + 8 <= total) {
    const uint32_t length = ReadU32(p + offset);
    const uint32_t type = ReadU32(p + offset + 4);
    if (offset + 8 + size_t(length) > total) {
      return Status::Error(path + ": truncated chunk at byte " + std::to_string(offset));
    }
    if (first && type != kChunkJson)
      return Status::Error(path + ": the first GLB chunk is not JSON");
    if (first) {
      chunks.json.assign(data.data() + offset + 8, length);
    } else if (type == kChunkBin && !chunks.bin) {
      chunks.bin.emplace(data.data() + offset + 8, length);
    }
    first = false;
    offset += 8 + size_t(length);
  }
  if (first) return Status::Error(path + ": the GLB has no JSON chunk");
  return chunks;
}

namespace {

// The GLB's header, its JSON chunk (padded with spaces) and, with a BIN chunk
// of `bin_size` bytes (padded with zeros after them), that chunk's header.
// Errors: over 4 GiB (a GLB's 32-bit length cannot describe it).
Result<std::string> GlbHead(std::string json, std::optional<size_t> bin_size,
                            const std::string& path) {
  while (json.size() % 4 != 0) json.push_back(' ');
  const size_t bin_chunk = bin_size ? *bin_size + (4 - *bin_size % 4) % 4 : 0;
  const size_t total = 12 + 8 + json.size() + (bin_size ? 8 + bin_chunk : 0);
  if (total > 0xFFFFFFFFull) {
    return Status::Error(path + ": the output would be " + std::to_string(total) +
                         " bytes, more than a GLB can hold (4 GiB)");
  }
  std::string head;
  AppendU32(head, kGlbMagic);
  AppendU32(head, 2);
  AppendU32(head, static_cast<uint32_t>(total));
  AppendU32(head, static_cast<uint32_t>(json.size()));
  AppendU32(head, kChunkJson);
  head.append(json);
  if (bin_size) {
    AppendU32(head, static_cast<uint32_t>(bin_chunk));
    AppendU32(head, kChunkBin);
  }
  return head;
}

std::string BinPadding(size_t bin_size) { return std::string((4 - bin_size % 4) % 4, '\0'); }

}  // namespace

Result<std::string> WriteGlb(const std::string& json, const std::optional<std::string>& bin,
                             const std::string& path) {
  Result<std::string> head =
      GlbHead(json, bin ? std::optional<size_t>(bin->size()) : std::nullopt, path);
  if (!head.ok()) return head.status();
  std::string out = std::move(head).value();
  if (bin) {
    out.append(*bin);
    out.append(BinPadding(bin->size()));
  }
  return out;
}

Status WriteGlbPieces(OutputFile& out, std::string json, size_t bin_size,
                      const std::function<Status(OutputFile&)>& write_bin,
                      const std::string& path) {
  Result<std::string> head = GlbHead(std::move(json), bin_size, path);
  if (!head.ok()) return head.status();
  if (Status s = out.Write(head.value()); !s.ok()) return s;
  if (Status s = write_bin(out); !s.ok()) return s;
  return out.Write(BinPadding(bin_size));
}

std::string Base64(const std::string& bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const uint32_t v = (uint32_t(uint8_t(bytes[i])) << 16) |
                       (uint32_t(uint8_t(bytes[i + 1])) << 8) | uint32_t(uint8_t(bytes[i + 2]));
    for (int k = 3; k >= 0; --k) out.push_back(kAlphabet[(v >> (6 * k)) & 63]);
  }
  if (i < bytes.size()) {
    uint32_t v = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) v |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::optional<std::string> DecodeDataUri(const std::string& uri) {
  if (uri.rfind("data:", 0) != 0) return std::nullopt;
  const size_t comma = uri.find(',');
  if (comma == std::string::npos || uri.compare(comma - 7, 7, ";base64") != 0) return std::nullopt;
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  uint32_t bits = 0;
  int count = 0;
  for (size_t i = comma + 1; i < uri.size() && uri[i] != '='; ++i) {
    const int v = value(uri[i]);
    if (v < 0) return std::nullopt;
    bits = (bits << 6) | uint32_t(v);
    count += 6;
    if (count >= 8) {
      count -= 8;
      out.push_back(static_cast<char>((bits >> count) & 0xFF));
    }
  }
  return out;
}

}  // namespace gazebake::io
