// Test and benchmark fixtures of the vision stage, built from the real
// OpenCV sample photographs copied into data/vision/ (see its README):
// the box model, the scene with the box blacked out, and synthetic views of
// the box pasted into that real background at a known depth and position.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "vision/camera.h"
#include "vision/object_model.h"

namespace semloc::vision::testdata {

// Absolute path of a file under data/vision/.
std::string DataPath(const std::string& relative);

// box_in_scene.png with the box (as measured by hand, with a margin) filled
// black: a real cluttered background that does not contain the box.
cv::Mat BackgroundWithoutBox();

// A synthetic view: `object` (its whole image is the object) scaled by
// `scale`, rotated by `rotation_deg` in the image plane about its centre,
// centred at `centre` on a copy of `background`, then blurred (Gaussian,
// sigma `blur`) and given Gaussian noise of `noise` grey levels (from `seed`).
cv::Mat PasteObject(const cv::Mat& background, const cv::Mat& object, double scale,
                    cv::Point2d centre, double rotation_deg, double blur, double noise,
                    unsigned seed);

// The approach sequence of data/vision/sequence/ (its README): a robot on the
// map corridor.json drives along y = 1 m from x = 2 m towards the box
// (box.png, reference distance 0.5 m) standing at (4, 1.1), 0.25 m a frame,
// 5 frames; each image is the box pasted into BackgroundWithoutBox() at the
// depth and column the pinhole camera camera.json gives, with blur and noise
// (seeded), saved as JPEG (quality 92) as <dir>/frame_<i>.jpg, listed with
// odometry and truth in <dir>/images.jsonl. Returns the true poses.
std::vector<Pose2> WriteApproachSequence(const std::string& dir);

}  // namespace semloc::vision::testdata
