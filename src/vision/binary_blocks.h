// Base64 blocks of OpenCV FileStorage YAML, decoded before OpenCV sees them.
//
// An object model file (vision/object_model.h) stores its matrices as
// FileStorage base64 blocks:
//   data: !!binary |
//      MWYgICAgICAgICAgICAgICAgICAgICAg...
// each block the base64 of a 24-byte header (the element type, e.g. "1f",
// padded with spaces) and the elements' little-endian bytes. OpenCV 4.6's
// reader loops forever on some blocks (a header naming no type; found by
// tools/fuzz's object_model target), so the loader hands it no base64:
// PlainBinaryBlocks rewrites every block as the YAML flow list of its
// values, which FileStorage reads as it reads a list it wrote itself.
#pragma once

#include <string>
#include <string_view>

namespace semloc::vision {

// `text` with each `!!binary |` block replaced by `[v0, v1, ...]`. Throws
// Error(kInput) "<path>:<line>: ..." for a block that is not base64 of a
// header with one element type (u c w s i f d, with an optional count) and
// a whole number of elements: a character outside the alphabet, a bad
// length or padding, an unknown type.
std::string PlainBinaryBlocks(std::string_view text, const std::string& path);

}  // namespace semloc::vision
