#pragma once

namespace gazebake::io {

// Whether a .gltf's buffer and image URIs may name files outside its folder
// (by "..", or a symbolic link out). Refused unless the user passes
// --allow-outside-uris; a scheme, an absolute path or a NUL byte is refused
// either way.
enum class OutsideUris {
  kRefused,
  kAllowed,
};

}  // namespace gazebake::io
