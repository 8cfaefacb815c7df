#include "imageio/image_io.h"

#include <dlfcn.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "common/error.h"
#include "support/process.h"

namespace semloc::imageio {
namespace {

namespace fs = std::filesystem;
using semloc::testing::MakeTempDir;
using semloc::testing::RunProcess;
using semloc::testing::SourcePath;
using semloc::testing::WriteFile;

// A grey gradient with a bright square: every pixel value is known.
cv::Mat GreyPattern() {
  cv::Mat image(30, 40, CV_8UC1);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) image.at<uchar>(y, x) = static_cast<uchar>(4 * x + y);
  }
  image(cv::Rect(10, 5, 8, 8)).setTo(250);
  return image;
}

// A smooth colour image (JPEG keeps such images close to the original).
cv::Mat ColourPattern() {
  cv::Mat image(48, 64, CV_8UC3);
  for (int y = 0; y < image.rows; ++y) {
    for (int x = 0; x < image.cols; ++x) {
      image.at<cv::Vec3b>(y, x) = {static_cast<uchar>(3 * x), static_cast<uchar>(4 * y),
                                   static_cast<uchar>(120)};
    }
  }
  return image;
}

double MeanAbsDifference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff;
  cv::absdiff(a, b, diff);
  cv::Scalar s = cv::mean(diff);
  return (s[0] + s[1] + s[2]) / a.channels();
}

// Runs `fn`, which must throw Error of `kind`; returns its message.
template <typename Fn>
std::string ErrorOf(Fn fn, Error::Kind kind) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), kind) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no Error thrown";
  return "";
}

TEST(ImageIo, RoundTripsPngExactly) {
  const std::string dir = MakeTempDir("semloc-imageio");
  const std::string path = dir + "/grey.png";
  const cv::Mat grey = GreyPattern();
  WriteImage(path, grey);
  cv::Mat back = ReadImage(path, ReadMode::kGrey);
  ASSERT_EQ(back.type(), CV_8UC1);
  ASSERT_EQ(back.size(), grey.size());
  EXPECT_EQ(cv::norm(back, grey, cv::NORM_INF), 0);
  // kColour expands grey to three equal channels.
  cv::Mat colour = ReadImage(path, ReadMode::kColour);
  ASSERT_EQ(colour.type(), CV_8UC3);
  std::vector<cv::Mat> channels;
  cv::split(colour, channels);
  for (const auto& c : channels) EXPECT_EQ(cv::norm(c, grey, cv::NORM_INF), 0);
  fs::remove_all(dir);
}

TEST(ImageIo, UnchangedKeepsSixteenBitDepth) {
  const std::string dir = MakeTempDir("semloc-imageio");
  const std::string path = dir + "/deep.png";
  cv::Mat deep(10, 12, CV_16UC1);
  for (int i = 0; i < deep.rows * deep.cols; ++i) deep.at<uint16_t>(i) = uint16_t(1000 * i + 7);
  WriteImage(path, deep);
  cv::Mat back = ReadImage(path, ReadMode::kUnchanged);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, deep, cv::NORM_INF), 0);
  EXPECT_EQ(ReadImage(path, ReadMode::kGrey).type(), CV_8UC1);  // kGrey is 8-bit
  fs::remove_all(dir);
}

TEST(ImageIo, RoundTripsJpegWithTheQualityAsked) {
  const std::string dir = MakeTempDir("semloc-imageio");
  const cv::Mat colour = ColourPattern();
  WriteImage(dir + "/high.jpg", colour, {.jpeg_quality = 95});
  WriteImage(dir + "/low.jpeg", colour, {.jpeg_quality = 5});
  cv::Mat high = ReadImage(dir + "/high.jpg", ReadMode::kColour);
  cv::Mat low = ReadImage(dir + "/low.jpeg", ReadMode::kColour);
  ASSERT_EQ(high.type(), CV_8UC3);
  ASSERT_EQ(high.size(), colour.size());
  EXPECT_LT(MeanAbsDifference(high, colour), 2.0);
  // The quality reaches the encoder: a smaller file, further from the original.
  EXPECT_LT(fs::file_size(dir + "/low.jpeg"), fs::file_size(dir + "/high.jpg"));
  EXPECT_GT(MeanAbsDifference(low, colour), MeanAbsDifference(high, colour));
  // A real photograph (the repository's box_in_scene.png) decodes too.
  cv::Mat photo = ReadImage(SourcePath("data/vision/images/box_in_scene.png"), ReadMode::kGrey);
  EXPECT_GT(photo.cols, 100);
  fs::remove_all(dir);
}

TEST(ImageIo, MissingEmptyAndCorruptFilesAreInputErrorsNamingThePath) {
  const std::string dir = MakeTempDir("semloc-imageio");
  const std::string missing = dir + "/nothing.png";
  EXPECT_NE(ErrorOf([&] { ReadImage(missing, ReadMode::kGrey); }, Error::Kind::kInput)
                .find(missing + ": no such image file"),
            std::string::npos);
  EXPECT_NE(ErrorOf([&] { ReadImage(dir, ReadMode::kGrey); }, Error::Kind::kInput)
                .find(dir + ": no such image file"),
            std::string::npos);
  WriteFile(dir + "/empty.png", "");
  EXPECT_NE(ErrorOf([&] { ReadImage(dir + "/empty.png", ReadMode::kGrey); }, Error::Kind::kInput)
                .find(dir + "/empty.png: image file is empty"),
            std::string::npos);
  // Not an image at all: said so, with the formats that are read.
  WriteFile(dir + "/text.png", "this is not a picture\n");
  std::string text =
      ErrorOf([&] { ReadImage(dir + "/text.png", ReadMode::kGrey); }, Error::Kind::kInput);
  EXPECT_NE(text.find(dir + "/text.png: not an image"), std::string::npos) << text;
  EXPECT_NE(text.find("JPEG"), std::string::npos) << text;
  // An image signature followed by garbage: damaged, not "not an image".
  WriteFile(dir + "/broken.png", std::string("\x89PNG\r\n\x1a\n", 8) + std::string(200, 'x'));
  WriteFile(dir + "/broken.jpg", std::string("\xff\xd8\xff\xe0", 4) + std::string(200, '\x01'));
  for (const char* name : {"/broken.png", "/broken.jpg"}) {
    std::string broken =
        ErrorOf([&] { ReadImage(dir + name, ReadMode::kColour); }, Error::Kind::kInput);
    EXPECT_NE(broken.find(dir + name + ": cannot decode the image"), std::string::npos) << broken;
  }
  fs::remove_all(dir);
}

TEST(ImageIo, AnImageOfTooManyPixelsIsRefusedFromItsHeader) {
  const std::string dir = MakeTempDir("semloc-imageio");
  // A PNG whose header says 30000 x 30000 RGB (2.7 GB decoded), with one
  // small IDAT chunk and IEND: 68 bytes, refused before any pixel is decoded.
  const unsigned char bytes[] = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
      0x44, 0x52, 0x00, 0x00, 0x75, 0x30, 0x00, 0x00, 0x75, 0x30, 0x08, 0x02, 0x00, 0x00,
      0x00, 0xe9, 0x45, 0x6f, 0xed, 0x00, 0x00, 0x00, 0x0b, 0x49, 0x44, 0x41, 0x54, 0x78,
      0x9c, 0x63, 0x60, 0x40, 0x05, 0x00, 0x00, 0x10, 0x00, 0x01, 0x39, 0xbd, 0x8f, 0x65,
      0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  const std::string header(reinterpret_cast<const char*>(bytes), sizeof bytes);
  WriteFile(dir + "/huge.png", header);
  const std::string m =
      ErrorOf([&] { ReadImage(dir + "/huge.png", ReadMode::kColour); }, Error::Kind::kInput);
  EXPECT_NE(m.find(dir + "/huge.png: the image has more pixels than the " +
                   std::to_string(kMaxImagePixels) + " semloc decodes"),
            std::string::npos)
      << m;
  // An ordinary image still reads.
  const cv::Mat small(4, 3, CV_8UC3, cv::Scalar(1, 2, 3));
  WriteImage(dir + "/small.png", small);
  EXPECT_EQ(ReadImage(dir + "/small.png", ReadMode::kColour).cols, 3);
  fs::remove_all(dir);
}

TEST(ImageIo, WriteErrorsNameThePath) {
  const std::string dir = MakeTempDir("semloc-imageio");
  const std::string no_folder = dir + "/no/such/folder/out.png";
  std::string message =
      ErrorOf([&] { WriteImage(no_folder, GreyPattern()); }, Error::Kind::kRuntime);
  EXPECT_NE(message.find(no_folder + ": cannot write the image"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(no_folder));
  const std::string no_format = dir + "/out.notaformat";
  message = ErrorOf([&] { WriteImage(no_format, GreyPattern()); }, Error::Kind::kInput);
  EXPECT_NE(message.find(no_format + ": the file name's extension names no image format"),
            std::string::npos)
      << message;
  message = ErrorOf([&] { WriteImage(dir + "/e.png", cv::Mat()); }, Error::Kind::kRuntime);
  EXPECT_NE(message.find(dir + "/e.png: no picture to write"), std::string::npos) << message;
  message = ErrorOf([&] { WriteImage(dir + "/q.jpg", GreyPattern(), {.jpeg_quality = 101}); },
                    Error::Kind::kRuntime);
  EXPECT_NE(message.find("0-100"), std::string::npos) << message;
  fs::remove_all(dir);
}

TEST(ImageIo, ConcurrentFirstUseOpensTheModuleOnce) {
  // Under ctest each TEST is its own process, so this is the first use here.
  const std::string dir = MakeTempDir("semloc-imageio");
  WriteImage(dir + "/g.png", GreyPattern());
  std::vector<cv::Mat> read(4);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < read.size(); ++i) {
    threads.emplace_back([&, i] { read[i] = ReadImage(dir + "/g.png", ReadMode::kGrey); });
  }
  for (auto& t : threads) t.join();
  for (const auto& image : read) EXPECT_EQ(cv::norm(image, GreyPattern(), cv::NORM_INF), 0);
  fs::remove_all(dir);
}

TEST(ImageIoModule, OpensTheFirstCandidateThatExists) {
  const std::string dir = MakeTempDir("semloc-imageio");
  ImageModule module = ImageModule::Open({dir + "/absent.so", SEMLOC_IMAGEIO_MODULE_PATH});
  EXPECT_EQ(module.path(), SEMLOC_IMAGEIO_MODULE_PATH);
  module.Write(dir + "/m.png", GreyPattern(), {});
  EXPECT_EQ(cv::norm(module.Read(dir + "/m.png", ReadMode::kGrey), GreyPattern(), cv::NORM_INF), 0);
  fs::remove_all(dir);
}

TEST(ImageIoModule, NoModuleIsARuntimeErrorListingWhereItLooked) {
  const std::string dir = MakeTempDir("semloc-imageio");
  std::string message = ErrorOf(
      [&] {
        ImageModule::Open({dir + "/a/semloc_imageio.so", dir + "/b.so"});
      },
      Error::Kind::kRuntime);
  EXPECT_NE(message.find("cannot find semloc's image codec module"), std::string::npos);
  EXPECT_NE(message.find(dir + "/a/semloc_imageio.so, " + dir + "/b.so"), std::string::npos)
      << message;
  EXPECT_NE(message.find("SEMLOC_IMAGEIO_MODULE"), std::string::npos) << message;
  fs::remove_all(dir);
}

TEST(ImageIoModule, AFileThatIsNoModuleIsRefusedWithTheReason) {
  const std::string dir = MakeTempDir("semloc-imageio");
  WriteFile(dir + "/fake.so", "not an ELF file");
  std::string message =
      ErrorOf([&] { ImageModule::Open({dir + "/fake.so"}); }, Error::Kind::kRuntime);
  EXPECT_NE(message.find(dir + "/fake.so: cannot load the image codec module"), std::string::npos)
      << message;
  // A real shared library without the entry points: the C library itself.
  Dl_info info{};
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&std::getenv), &info), 0);
  message = ErrorOf([&] { ImageModule::Open({info.dli_fname}); }, Error::Kind::kRuntime);
  EXPECT_NE(message.find(std::string(info.dli_fname) + ": not a semloc image codec module"),
            std::string::npos)
      << message;
  fs::remove_all(dir);
}

TEST(ImageIoModule, SearchPathHonoursTheOverrideAlone) {
  const char* before = std::getenv("SEMLOC_IMAGEIO_MODULE");
  const std::string saved = before ? before : "";
  ::setenv("SEMLOC_IMAGEIO_MODULE", "/opt/x/semloc_imageio.so", 1);
  EXPECT_EQ(ModuleSearchPath(), std::vector<std::string>{"/opt/x/semloc_imageio.so"});
  ::setenv("SEMLOC_IMAGEIO_MODULE", "", 1);  // empty: as if unset
  std::vector<std::string> path = ModuleSearchPath();
  ::unsetenv("SEMLOC_IMAGEIO_MODULE");
  EXPECT_EQ(path, ModuleSearchPath());
  if (before) ::setenv("SEMLOC_IMAGEIO_MODULE", saved.c_str(), 1);
  // Next to this executable, then ../lib, ../lib/semloc (installed), then
  // where the build wrote it.
  const fs::path exe = fs::read_symlink("/proc/self/exe").parent_path();
  ASSERT_EQ(path.size(), 4u);
  EXPECT_EQ(path[0], (exe / "semloc_imageio.so").lexically_normal().string());
  EXPECT_EQ(path[1], (exe / "../lib/semloc_imageio.so").lexically_normal().string());
  EXPECT_EQ(path[2], (exe / "../lib/semloc/semloc_imageio.so").lexically_normal().string());
  EXPECT_EQ(path[3], fs::path(SEMLOC_IMAGEIO_MODULE_PATH).lexically_normal().string());
}

// The semloc binary with SEMLOC_IMAGEIO_MODULE set: a bad path is a clear
// error (exit 1) naming it, a good one is used.
TEST(ImageIoCli, SemlocReportsAMissingModuleAndUsesTheOverride) {
  const std::string dir = MakeTempDir("semloc-imageio-cli");
  const std::string training = SourcePath("data/vision/training");
  auto missing =
      RunProcess("/usr/bin/env", {"SEMLOC_IMAGEIO_MODULE=" + dir + "/gone.so", SEMLOC_BINARY,
                                  "models", "train", "--images", training, "--out", dir + "/m1"});
  EXPECT_EQ(missing.exit_code, 1) << missing.err;
  EXPECT_NE(missing.err.find("cannot find semloc's image codec module"), std::string::npos)
      << missing.err;
  EXPECT_NE(missing.err.find(dir + "/gone.so"), std::string::npos) << missing.err;
  EXPECT_FALSE(fs::exists(dir + "/m1/box.yml"));

  auto found =
      RunProcess("/usr/bin/env",
                 {std::string("SEMLOC_IMAGEIO_MODULE=") + SEMLOC_IMAGEIO_MODULE_PATH, SEMLOC_BINARY,
                  "models", "train", "--images", training, "--out", dir + "/m2"});
  EXPECT_EQ(found.exit_code, 0) << found.err;
  EXPECT_FALSE(fs::is_empty(dir + "/m2"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace semloc::imageio
