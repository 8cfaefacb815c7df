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

// A matrix's fields before its data, as FileStorage writes them.
std::string Matrix(const std::string& dt, const std::string& indent = "   ") {
  return "m: !!opencv-matrix\n" + indent + "rows: 1\n" + indent + "cols: 2\n" + indent +
         "dt: " + dt + "\n";
}

TEST(ModelTextTest, ABlockBecomesTheListOfItsValues) {
  const std::string floats = std::string("\x00\x00\x80\x3f\x00\x00\x20\xc0", 8);  // 1, -2.5
  const std::string text = "%YAML:1.0\n" + Matrix("f") + "   data: !!binary |\n      " +
                           Block("1f", floats) + "\nnext: 3\n";
  EXPECT_EQ(ModelTextForOpenCv(text, "m.yml"),
            "%YAML:1.0\n" + Matrix("f") + "   data: [1., -2.5]\nnext: 3\n");
  // A block over several lines, of bytes.
  const std::string bytes = Block("1u", std::string("\x00\x07\xff", 3));
  EXPECT_EQ(ModelTextForOpenCv("%YAML:1.0\n---\n" + Matrix("u", "  ") + "  data: !!binary |\n    " +
                                   bytes.substr(0, 8) + "\n    " + bytes.substr(8) + "\n",
                               "m.yml"),
            "%YAML:1.0\n---\n" + Matrix("u", "  ") + "  data: [0, 7, 255]\n");
  // Text without blocks is left as it is, a flow list over several lines
  // and a blank line too.
  const std::string plain = "%YAML:1.0\nlabel: fire_plug\nformat: semloc-object-model\n" +
                            Matrix("u") + "   data: [ 1,\n       2 ]\n\nx: -2.5e-3\n";
  EXPECT_EQ(ModelTextForOpenCv(plain, "m.yml"), plain);
}

// The header that made OpenCV 4.6's reader loop forever (all zero bytes: no
// type), and the other ways a block can be broken, are errors naming the line.
TEST(ModelTextTest, BrokenBlocksAreErrorsNamingTheLine) {
  const std::string y = "%YAML:1.0\n" + Matrix("u");
  ExpectError(y + "   data: !!binary |\n      " + std::string(32, 'A') + "\n",
              "m.yml:6: not a valid object model: a base64 block must name one element type");
  ExpectError(y + "   data: !!binary |\n      ####\n",
              "m.yml:6: not a valid object model: a base64 block is not base64");
  ExpectError(y + "   data: !!binary |\n      AAA\n", "is not base64");
  ExpectError(y + "   data: !!binary |\n      A=AA\n", "is not base64");
  ExpectError(y + "   data: !!binary |AAAA\n", "must be '!!binary |' at the end of its line");
  ExpectError(y + "   data: !!binary |\n      " + Block("1q", "") + "\n",
              "unknown element type 'q'");
  ExpectError(y + "   data: !!binary |\n      " + Block("1f", "abc") + "\n",
              "holds a part of an element");
  ExpectError(y + "   data: !!binary |\n      QUJD\n", "is shorter than its header");
  // A block's lines end at the first blank or shallower line.
  ExpectError(y + "   data: !!binary |\n      " + Block("1u", "a") + "\n\n      QUJD\n",
              "m.yml:9: not a valid object model: an indented line that continues no matrix data");
}

// FileStorage picks its parser from the text (its XML parser crashed on a
// broken file), and reserves a matrix's memory from its sizes before it
// reads the data: both are refused here, naming the line.
TEST(ModelTextTest, NoYamlHeaderAndBadMatrixSizesAreErrorsNamingTheLine) {
  ExpectError("<?xmlA1\tm=", "m.yml:1: not a valid object model: it must start with %YAML");
  ExpectError("", "m.yml:1: not a valid object model: it must start with %YAML");
  ExpectError("%YAML:1.0 !!binary |\n",
              "m.yml:1: not a valid object model: its first line must be "
              "%YAML:1.0");
  ExpectError("%YAML:1.\n", "its first line must be %YAML:1.0");
  ExpectError("%YAMLx1.0\n", "its first line must be %YAML:1.0");
  EXPECT_EQ(ModelTextForOpenCv("%YAML 1.2\r\nx: 1\n", "m.yml"), "%YAML 1.2\r\nx: 1\n");
  const std::string y = "%YAML:1.0\nm: !!opencv-matrix\n";
  ExpectError(y + "   rows: 4\n   cols: 2x\n",
              "m.yml:4: not a valid object model: a matrix's cols must be a whole number");
  ExpectError(y + "   rows: -4\n", "m.yml:3: not a valid object model: a matrix's rows must be");
  ExpectError(y + "   rows: 1234567890\n", "a matrix's rows must be a whole number");
  ExpectError(
      y + "   rows: 65536\n   cols: 1025\n",
      "m.yml:4: not a valid object model: a matrix of 65536 x 1025 is larger than any model");
  // Channels count: 2^25 elements of 3 channels is beyond the limit.
  ExpectError(y + "   rows: 32768\n   cols: 1024\n   dt: 3f\n",
              "m.yml:5: not a valid object model: a matrix of 32768 x 1024 x 3 channels is larger");
  // OpenCV reads the fields by name: a cols: before rows: would escape the
  // product, a field twice or missing is refused too.
  ExpectError(y + "   cols: 999999999\n   rows: 999999999\n",
              "m.yml:3: not a valid object model: a matrix's fields are rows:, cols:, dt: and "
              "data:, in that order, not cols: here");
  ExpectError(y + "   rows: 1\n   rows: 1\n", "in that order, not rows: here");
  ExpectError(y + "   rows: 1\n   cols: 1\n   dt: u\n   data: []\n   data: []\n",
              "m.yml:7: not a valid object model: a matrix's fields are");
  ExpectError(y + "   rows: 1\n   cols: 1\n",
              "m.yml:2: not a valid object model: a matrix needs rows:, cols:, dt: and data:");
  ExpectError(y + "   rows: 1\n   cols: 1\n   dt: u\nx: 1\n",
              "m.yml:2: not a valid object model: "
              "a matrix needs");
  ExpectError(y + "   rows: 1\n   cols: 1\n   dt: 5u\n", "a matrix's dt must be an element type");
  ExpectError(y + "   rows: 1\n   cols: 1\n   dt: fu\n", "a matrix's dt must be an element type");
  // At the limit, and CR line ends, are fine.
  const std::string fine = y + "   rows: 65536\n   cols: 1024\n   dt: f\n   data: []\n";
  EXPECT_EQ(ModelTextForOpenCv(fine, "m.yml"), fine);
  const std::string cr = y + "   rows: 8\r\n   cols: 3 \r\n   dt: 2u\r\n   data: []\r\n";
  EXPECT_EQ(ModelTextForOpenCv(cr, "m.yml"), cr);
}

// OpenCV's YAML parser looped forever on a few misplaced lines, and on a
// "!!binary |" inside a string (found by tools/fuzz's object_model target):
// only the layout FileStorage writes for a model reaches it.
TEST(ModelTextTest, LinesOutsideTheLayoutFileStorageWritesAreErrorsNamingTheLine) {
  ExpectError("%YAML:1.0\n t:f\nAAA-\na",
              "m.yml:2: not a valid object model: an indented line outside a matrix");
  ExpectError("%YAML:1.0\nAAA-\n",
              "m.yml:2: not a valid object model: a top-level line must be 'key: value'");
  ExpectError("%YAML:1.0\nt:f\n", "a top-level line must be 'key: value'");
  ExpectError("%YAML:1.0\nk: \n", "a top-level line must be 'key: value'");
  ExpectError("%YAML:1.0\nk:  x\n", "a top-level line must be 'key: value'");
  ExpectError("%YAML:1.0\na b: 1\n", "a top-level line must be 'key: value'");
  ExpectError("%YAML:1.0\n\tk: 1\n", "a top-level line must be 'key: value'");
  ExpectError("%YAML:1.0\nx: 1\n---\n", "m.yml:3: not a valid object model: a top-level line");
  const std::string m = "%YAML:1.0\nm: !!opencv-matrix\n   rows: 1\n";
  ExpectError(m + "  cols: 1\n",
              "m.yml:4: not a valid object model: a matrix's fields must be indented alike");
  ExpectError(m + "     cols: 1\n",
              "m.yml:4: not a valid object model: an indented line that continues no matrix data");
  ExpectError(m + "   size: 1\n", "a matrix's fields are rows:, cols:, dt: and data:");
  ExpectError(m + "   cols 1\n", "a matrix's field must be 'key: value'");
  ExpectError("%YAML:1.0\nx: 1\n   cols: 1\n",
              "m.yml:3: not a valid object model: an indented line outside a matrix");
  // Values: a number or a name. OpenCV's parser decoded a "!!binary |"
  // inside a string as base64 and looped forever
  // (regressions/object_model/binary_tag_inside_a_scalar_hang.yml); it takes
  // "!^" for the same tag, and reads more YAML after a ':' or a '['.
  const std::string name_only = "a top-level value must be a number, a name";
  ExpectError("%YAML:1.0\ni: \xffro   data: !!binary |\xe8\xe8y54HAIA\n",
              "m.yml:2: not a valid object model: " + name_only);
  ExpectError("%YAML:1.0\ni: ro   data: !^binary |AAAA\n", name_only);
  ExpectError("%YAML:1.0\nlabel: wow!!\n", name_only);
  ExpectError("%YAML:1.0\nlabel: a: [\n", name_only);
  ExpectError("%YAML:1.0\nlabel: \"a: b\"\n", name_only);
  ExpectError("%YAML:1.0\nk: [1, 2]\n", name_only);
  ExpectError("%YAML:1.0\nk: a b\n", name_only);
  ExpectError("%YAML:1.0\nk: x # comment\n", name_only);
  const std::string d = "%YAML:1.0\n" + Matrix("u");
  ExpectError(d + "   data: {a: 1}\n", "a matrix's data must be a list or a base64 block");
  ExpectError(d + "   data: [ 1, x ]\n",
              "m.yml:6: not a valid object model: a matrix's data must be a list of numbers");
  ExpectError(d + "   data: [ 1,\n      !!x ]\n",
              "m.yml:7: not a valid object model: a matrix's data must be a list of numbers");
  // What FileStorage writes of numbers passes.
  const std::string numbers =
      "%YAML:1.0\n" + Matrix("d") + "   data: [ -1.5e+10, .Nan, -.Inf, .Inf,\n       3. ]\n";
  EXPECT_EQ(ModelTextForOpenCv(numbers, "m.yml"), numbers);
}

}  // namespace
}  // namespace semloc::vision
