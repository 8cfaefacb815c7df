# Vision: object models from training images, SIFT detection, range/bearing,
# image sequences (image lists -> detection-log frames).
# No imgcodecs: image files go through semloc_imageio (its module loads the
# codecs on first use), which keeps them out of every process's start.
find_package(OpenCV REQUIRED COMPONENTS core imgproc features2d calib3d flann)

semloc_library(vision
  SOURCES model_text.cc camera.cc json_file.cc object_model.cc detector.cc image_sequence.cc
  DEPS semloc_common semloc_map semloc_log semloc_imageio ${OpenCV_LIBS} nlohmann_json::nlohmann_json)
# SYSTEM: OpenCV's headers trip C++20 deprecation warnings we cannot fix.
target_include_directories(semloc_vision SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})

# Fixtures built from the real photographs in data/vision (tests and bench).
semloc_library(vision_testdata SOURCES vision_test_support.cc DEPS semloc_vision)

semloc_test(semloc_vision_test
  SOURCES model_text_test.cc camera_test.cc object_model_test.cc detector_test.cc image_sequence_test.cc
          vision_cli_test.cc localize_images_cli_test.cc
  DEPS semloc_vision semloc_vision_testdata semloc_test_support)
