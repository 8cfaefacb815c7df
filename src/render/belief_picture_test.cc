#include "render/belief_picture.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "common/error.h"
#include "imageio/image_io.h"

namespace semloc::render {
namespace {

map::Map SquareRoom() {
  map::Map m;
  m.name = "room";
  m.min = {0, 0};
  m.max = {10, 5};
  m.walls = {{{0, 0}, {10, 0}}, {{10, 0}, {10, 5}}, {{10, 5}, {0, 5}}, {{0, 5}, {0, 0}}};
  m.nodes = {{"n0", 2, 2.5}, {"n1", 8, 2.5}};
  m.edges = {{0, 1, 1.5}};
  m.landmarks = {{"L1", "fire_plug", 9.8, 1.0, 0.7, 3.14, 0.3, 0.5}};
  return m;
}

TEST(BeliefPicture, WritesPngWithMapAspectAndParticles) {
  map::Map m = SquareRoom();
  BeliefScene scene;
  scene.map = &m;
  scene.particles = {{{5, 2.5, 0}, 1.0}, {{2, 2, 0}, 0.1}};
  scene.truth = Pose2{5, 2.5, 0};
  scene.estimate = Pose2{5.2, 2.4, 0.1};
  scene.title = "test";
  std::string path = (std::filesystem::temp_directory_path() /
                      ("semloc_belief_test_" + std::to_string(::getpid()) + ".png"))
                         .string();
  WriteBeliefPng(scene, path, {.max_side_px = 400});
  cv::Mat image = imageio::ReadImage(path, imageio::ReadMode::kColour);
  ASSERT_FALSE(image.empty());
  EXPECT_EQ(image.cols, 400 + kLegendBandPx);
  EXPECT_LT(image.rows, image.cols - kLegendBandPx);  // 10 m x 5 m map: wider than tall
  // The heaviest particle at the map centre is drawn (not white).
  // Centre of the map in pixels: x = 20 + 5 * scale, y = 24 + 20 + 2.5 * scale.
  double scale = (400 - 40) / 10.0;
  cv::Vec3b centre =
      image.at<cv::Vec3b>(static_cast<int>(44 + 2.5 * scale), static_cast<int>(20 + 5 * scale));
  EXPECT_NE(centre, cv::Vec3b(255, 255, 255));
  // The legend stays out of the map: the empty bottom-left of the room
  // (below the corridor band, no particle, node or landmark) is white.
  for (int py = image.rows - 52; py < image.rows - 24; ++py)
    for (int px = 24; px < 120; ++px)
      ASSERT_EQ(image.at<cv::Vec3b>(py, px), cv::Vec3b(255, 255, 255)) << px << "," << py;
  // ... and is drawn in its band: the fire plug's class colour is there.
  bool legend_drawn = false;
  for (int py = 0; py < image.rows; ++py)
    for (int px = 400; px < image.cols; ++px)
      legend_drawn = legend_drawn || image.at<cv::Vec3b>(py, px) != cv::Vec3b(255, 255, 255);
  EXPECT_TRUE(legend_drawn);
  std::filesystem::remove(path);
}

TEST(BeliefPicture, UnwritablePathIsAnError) {
  map::Map m = SquareRoom();
  BeliefScene scene;
  scene.map = &m;
  EXPECT_THROW(WriteBeliefPng(scene, "/nonexistent-dir/x.png"), Error);
}

}  // namespace
}  // namespace semloc::render
