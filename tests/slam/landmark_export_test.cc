#include "slam/landmark_export.h"

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "common/temp_path.h"
#include "core/error.h"

namespace panoair::slam {
namespace {

std::unique_ptr<map::Keyframe> KeyframeAt(core::TimestampNs t_ns) {
  auto kf = std::make_unique<map::Keyframe>();
  kf->t_ns = t_ns;
  feature::FeatureSet set;
  set.type = feature::DescriptorType::kOrb;
  set.keypoints.resize(4);
  set.descriptors = cv::Mat::zeros(4, 32, CV_8U);
  kf->features.sets.push_back(set);
  return kf;
}

std::vector<std::string> Lines(const std::filesystem::path& file) {
  std::ifstream in(file);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

TEST(LandmarkExport, WritesEachGoodLandmarkWithItsEarliestObserver) {
  map::Map map;
  const map::KeyframeId late = map.AddKeyframe(KeyframeAt(1'600'000'002'500'000'000));
  const map::KeyframeId early = map.AddKeyframe(KeyframeAt(1'600'000'001'000'000'001));
  // Created by the later keyframe, seen earlier too: the earlier time is the one written.
  const map::LandmarkId seen_twice =
      map.AddLandmark(Eigen::Vector3d(1.5, -2.25, 30.125), late, {0, 0});
  map.AddObservation(seen_twice, early, {0, 1});
  map.AddLandmark(Eigen::Vector3d(0.1, 0.2, 0.3), late, {0, 2});
  const map::LandmarkId bad = map.AddLandmark(Eigen::Vector3d(9, 9, 9), late, {0, 3});
  map.mutable_landmark(bad)->bad = true;

  const std::filesystem::path file = tests::UniqueTempPath("landmarks") += ".txt";
  WriteLandmarks(map, file);
  const std::vector<std::string> lines = Lines(file);
  std::filesystem::remove(file);
  ASSERT_EQ(lines.size(), 3u);
  EXPECT_EQ(lines[0], "# x y z observations t_first_observer_s");
  EXPECT_EQ(lines[1], "1.5 -2.25 30.125 2 1600000001.000000001");
  EXPECT_EQ(lines[2], "0.1 0.2 0.3 1 1600000002.500000000");
}

TEST(LandmarkExport, NamesTheFileItCannotWrite) {
  map::Map map;
  const std::filesystem::path file = "/nonexistent-dir/landmarks.txt";
  try {
    WriteLandmarks(map, file);
    FAIL() << "expected core::InputError";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace panoair::slam
