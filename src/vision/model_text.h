// The text of an object model file as OpenCV's FileStorage is given it.
//
// An object model (vision/object_model.h) is FileStorage YAML, and OpenCV
// 4.6's reader cannot be handed an arbitrary file: tools/fuzz's object_model
// target found it looping forever on a base64 block whose header names no
// type and on a few misplaced lines ("%YAML:1.\n t:f\nAAA-\na"), crashing on
// a file starting "<?xml" whatever the flags said, and reserving gigabytes
// from a damaged `rows:` or `cols:` line before finding the data short. So
// the loader reads the file itself first, in one pass over its lines
// (ModelTextForOpenCv), and hands OpenCV only the layout FileStorage writes
// for a model:
//  - the file starts with %YAML (FileStorage picks its parser from the text;
//    a model is YAML), then an optional "---";
//  - top-level lines are "key: value" (key of letters, digits and '_'), the
//    value a number or a name (letters, digits, _ . + -): all a model holds
//    (its label is a class, map::IsClassLabel), and no YAML tag, quote,
//    flow collection or comment (OpenCV acted on a "!!binary |", or "!^",
//    inside a string);
//  - a matrix is "key: !!opencv-matrix" with its fields rows:, cols:, dt:
//    and data: below, in that order and indented alike (OpenCV reads them
//    by name, so an order of its own would let a size escape the check);
//    only data's continuation lines (a long flow list, a base64 block) are
//    indented deeper; dt: is a type u c w s i f d with at most 4 channels;
//    data: a list of numbers or a base64 block; blank lines are allowed;
//  - rows: and cols: are whole numbers; rows x cols x channels is at most
//    kMaxMatrixElements;
//  - a base64 block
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
// as above. A broken file is ThrowBadModel naming the line: no %YAML, a line
// outside the layout, a size line that is no whole number or a matrix too
// large, a block that is not base64 (RFC 4648, padded) of a header with one
// element type (u c w s i f d, with an optional count) and a whole number of
// elements.
std::string ModelTextForOpenCv(std::string_view text, const std::string& path);

}  // namespace semloc::vision
