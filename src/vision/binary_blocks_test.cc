#include "vision/binary_blocks.h"

#include <gtest/gtest.h>

#include <string>

#include "common/error.h"

namespace semloc::vision {
namespace {

// The base64 of OpenCV's 24-byte header for `type` followed by `data`.
std::string Block(const std::string& type, const std::string& data) {
  std::string bytes = type + std::string(24 - type.size(), ' ') + data;
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t n = static_cast<uint8_t>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) n |= static_cast<uint8_t>(bytes[i + 1]) << 8;
    if (i + 2 < bytes.size()) n |= static_cast<uint8_t>(bytes[i + 2]);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
  }
  return out;
}

void ExpectError(const std::string& text, const std::string& fragment) {
  try {
    PlainBinaryBlocks(text, "m.yml");
    FAIL() << "accepted " << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(BinaryBlocksTest, ABlockBecomesTheListOfItsValues) {
  const std::string floats = std::string("\x00\x00\x80\x3f\x00\x00\x20\xc0", 8);  // 1, -2.5
  const std::string text =
      "%YAML:1.0\nm: !!opencv-matrix\n   rows: 1\n   data: !!binary |\n      " +
      Block("1f", floats) + "\nnext: 3\n";
  EXPECT_EQ(PlainBinaryBlocks(text, "m.yml"),
            "%YAML:1.0\nm: !!opencv-matrix\n   rows: 1\n   data: [1., -2.5]\nnext: 3\n");
  // A block over several lines, of bytes.
  const std::string bytes = Block("1u", std::string("\x00\x07\xff", 3));
  EXPECT_EQ(
      PlainBinaryBlocks("d: !!binary |\n  " + bytes.substr(0, 8) + "\n  " + bytes.substr(8) + "\n",
                        "m.yml"),
      "d: [0, 7, 255]\n");
  // Text without blocks is left as it is, a tag inside a scalar too.
  EXPECT_EQ(PlainBinaryBlocks("label: a !!binary b\n", "m.yml"), "label: a !!binary b\n");
}

// The header that made OpenCV 4.6's reader loop forever (all zero bytes: no
// type), and the other ways a block can be broken, are errors naming the line.
TEST(BinaryBlocksTest, BrokenBlocksAreErrorsNamingTheLine) {
  ExpectError("a: 1\nd: !!binary |\n   " + std::string(32, 'A') + "\n",
              "m.yml:2: a base64 block must name one element type");
  ExpectError("d: !!binary |\n   ####\n", "m.yml:1: a base64 block is not base64");
  ExpectError("d: !!binary |\n   AAA\n", "is not base64");
  ExpectError("d: !!binary |\n   A=AA\n", "is not base64");
  ExpectError("d: !!binary |AAAA\n", "must be '!!binary |' at the end of its line");
  ExpectError("d: !!binary |\n   " + Block("1q", "") + "\n", "unknown element type 'q'");
  ExpectError("d: !!binary |\n   " + Block("1f", "abc") + "\n", "holds a part of an element");
  ExpectError("d: !!binary |\n   QUJD\n", "is shorter than its header");
}

}  // namespace
}  // namespace semloc::vision
