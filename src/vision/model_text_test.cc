#include "vision/model_text.h"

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
    ModelTextForOpenCv(text, "m.yml");
    FAIL() << "accepted " << text;
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), Error::Kind::kInput);
    EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
  }
}

TEST(ModelTextTest, ABlockBecomesTheListOfItsValues) {
  const std::string floats = std::string("\x00\x00\x80\x3f\x00\x00\x20\xc0", 8);  // 1, -2.5
  const std::string text =
      "%YAML:1.0\nm: !!opencv-matrix\n   rows: 1\n   data: !!binary |\n      " +
      Block("1f", floats) + "\nnext: 3\n";
  EXPECT_EQ(ModelTextForOpenCv(text, "m.yml"),
            "%YAML:1.0\nm: !!opencv-matrix\n   rows: 1\n   data: [1., -2.5]\nnext: 3\n");
  // A block over several lines, of bytes.
  const std::string bytes = Block("1u", std::string("\x00\x07\xff", 3));
  EXPECT_EQ(ModelTextForOpenCv("%YAML:1.0\nd: !!binary |\n  " + bytes.substr(0, 8) + "\n  " +
                                   bytes.substr(8) + "\n",
                               "m.yml"),
            "%YAML:1.0\nd: [0, 7, 255]\n");
  // Text without blocks is left as it is, a tag inside a scalar too.
  EXPECT_EQ(ModelTextForOpenCv("%YAML:1.0\nlabel: a !!binary b\n", "m.yml"),
            "%YAML:1.0\nlabel: a !!binary b\n");
}

// The header that made OpenCV 4.6's reader loop forever (all zero bytes: no
// type), and the other ways a block can be broken, are errors naming the line.
TEST(ModelTextTest, BrokenBlocksAreErrorsNamingTheLine) {
  const std::string y = "%YAML:1.0\n";
  ExpectError(y + "d: !!binary |\n   " + std::string(32, 'A') + "\n",
              "m.yml:2: not a valid object model: a base64 block must name one element type");
  ExpectError(y + "d: !!binary |\n   ####\n",
              "m.yml:2: not a valid object model: a base64 block is not base64");
  ExpectError(y + "d: !!binary |\n   AAA\n", "is not base64");
  ExpectError(y + "d: !!binary |\n   A=AA\n", "is not base64");
  ExpectError(y + "d: !!binary |AAAA\n", "must be '!!binary |' at the end of its line");
  ExpectError(y + "d: !!binary |\n   " + Block("1q", "") + "\n", "unknown element type 'q'");
  ExpectError(y + "d: !!binary |\n   " + Block("1f", "abc") + "\n", "holds a part of an element");
  ExpectError(y + "d: !!binary |\n   QUJD\n", "is shorter than its header");
}

// FileStorage picks its parser from the text (its XML parser crashed on a
// broken file), and reserves a matrix's memory from its size lines before it
// reads the data: both are refused here, naming the line.
TEST(ModelTextTest, NoYamlHeaderAndBadMatrixSizesAreErrorsNamingTheLine) {
  ExpectError("<?xmlA1\tm=", "m.yml:1: not a valid object model: it must start with %YAML");
  ExpectError("", "m.yml:1: not a valid object model: it must start with %YAML");
  const std::string y = "%YAML:1.0\nm: !!opencv-matrix\n";
  ExpectError(y + "   rows: 4\n   cols: 2x\n",
              "m.yml:4: not a valid object model: a matrix's cols must be a whole number");
  ExpectError(y + "   rows: -4\n", "m.yml:3: not a valid object model: a matrix's rows must be");
  ExpectError(y + "   rows: 1234567890\n", "a matrix's rows must be a whole number");
  ExpectError(
      y + "   rows: 65536\n   cols: 1025\n",
      "m.yml:4: not a valid object model: a matrix of 65536 x 1025 is larger than any model");
  // At the limit, and sizes around a matrix's other lines, are fine.
  const std::string fine = y + "   rows: 65536\n   cols: 1024\n   dt: f\n   data: []\n";
  EXPECT_EQ(ModelTextForOpenCv(fine, "m.yml"), fine);
  EXPECT_EQ(ModelTextForOpenCv(y + "   rows: 8\r\n   cols:  3 \n", "m.yml"),
            y + "   rows: 8\r\n   cols:  3 \n");
}

}  // namespace
}  // namespace semloc::vision
