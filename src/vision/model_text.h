// The text of an object model file as OpenCV's FileStorage is given it.
//
// An object model (vision/object_model.h) is FileStorage YAML, and OpenCV
// 4.6's reader cannot be handed an arbitrary file: tools/fuzz's object_model
// target found it looping forever on a base64 block whose header names no
// type, crashing on a file starting "<?xml" whatever the flags said, and
// reserving gigabytes from a damaged `rows:` or `cols:` line before finding
// the data short. So the loader reads the file itself first, in one pass
// over its lines (ModelTextForOpenCv):
//  - the file must start with %YAML (FileStorage picks its parser from the
//    text; a model is YAML);
//  - each matrix's `rows:` and `cols:` lines must be whole numbers whose
//    product is at most kMaxMatrixElements;
//  - each base64 block
//      data: !!binary |
//         MWYgICAgICAgICAgICAgICAgICAgICAg...
//    (the base64 of a 24-byte header, the element type such as "1f" padded
//    with spaces, then the elements' little-endian bytes) is decoded and
//    rewritten as the YAML flow list of its values, `data: [v0, v1, ...]`,
//    which FileStorage reads as it reads a list it wrote itself.
#pragma once

#include <string>
#include <string_view>

namespace semloc::vision {

// Elements of one matrix: 2^26, five times 100,000 features' descriptors.
inline constexpr long long kMaxMatrixElements = 1LL << 26;

// Throws Error(kInput) "<where>: not a valid object model: <what> (retrain it
// with `semloc models train`)"; `where` is the file's path, or
// "<path>:<line>" when the problem is on one line.
[[noreturn]] void ThrowBadModel(const std::string& where, const std::string& what);

// `text` (the file at `path`) checked and with its base64 blocks as lists,
// as above. A broken file is ThrowBadModel naming the line: no %YAML, a size
// line that is no whole number or a matrix too large, a block that is not
// base64 (RFC 4648, padded) of a header with one element type (u c w s i f
// d, with an optional count) and a whole number of elements.
std::string ModelTextForOpenCv(std::string_view text, const std::string& path);

}  // namespace semloc::vision
