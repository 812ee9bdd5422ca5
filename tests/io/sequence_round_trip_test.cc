// Writes a small sequence with SequenceWriter and reads it back with SequenceReader: every
// value must survive, and the event stream must be the time-ordered merge of the two sensors.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgproc.hpp>

#include "core/error.h"
#include "io/sequence_reader.h"
#include "io/sequence_writer.h"
#include "test_sequence.h"

namespace panoair::io {
namespace {

using ::testing::ElementsAreArray;
using testing::MakeSmallSequence;
using testing::SmallSequence;
using testing::TempDir;

bool SameImage(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0.0;
}

std::vector<SequenceEvent> ReadAll(SequenceReader* reader) {
  std::vector<SequenceEvent> events;
  SequenceEvent event;
  while (reader->Next(&event)) events.push_back(event);
  return events;
}

// A compact, comparable form of an event stream: (is_image, timestamp).
std::vector<std::pair<bool, core::TimestampNs>> Signature(const std::vector<SequenceEvent>& ev) {
  std::vector<std::pair<bool, core::TimestampNs>> out;
  for (const SequenceEvent& e : ev) out.emplace_back(e.is_image(), e.t_ns());
  return out;
}

class SequenceRoundTripTest : public ::testing::Test {
 protected:
  void SetUp() override { testing::WriteSequence(Dir(), seq_); }
  std::filesystem::path Dir() const { return tmp_.path() / "seq"; }

  TempDir tmp_;
  SmallSequence seq_ = MakeSmallSequence();
};

TEST_F(SequenceRoundTripTest, EveryValueSurvives) {
  SequenceReader reader(Dir());
  EXPECT_EQ(reader.camera().width, testing::kWidth);
  EXPECT_EQ(reader.camera().height, testing::kHeight);
  EXPECT_EQ(reader.camera().rate_hz, seq_.camera.rate_hz);
  EXPECT_TRUE(reader.camera().T_b_c.matrix().isApprox(seq_.camera.T_b_c.matrix(), 1e-15));
  EXPECT_EQ(reader.imu().noise.gyroscope_noise_density, seq_.imu.noise.gyroscope_noise_density);
  EXPECT_EQ(reader.imu().noise.rate_hz, seq_.imu.noise.rate_hz);

  EXPECT_THAT(reader.image_timestamps(), ElementsAreArray(seq_.image_t_ns));
  EXPECT_EQ(reader.image_timestamps().front(), 1403636579763555584);  // > 2^53, exact
  EXPECT_EQ(reader.num_images(), seq_.images.size());
  EXPECT_EQ(reader.num_imu_samples(), seq_.imu_samples.size());
  EXPECT_EQ(reader.imu_span().first_t_ns, seq_.imu_samples.front().t_ns);
  EXPECT_EQ(reader.imu_span().last_t_ns, seq_.imu_samples.back().t_ns);
  core::TimestampNs max_gap = 0;
  for (std::size_t k = 1; k < seq_.imu_samples.size(); ++k) {
    max_gap = std::max(max_gap, seq_.imu_samples[k].t_ns - seq_.imu_samples[k - 1].t_ns);
  }
  EXPECT_GT(max_gap, 0);
  EXPECT_EQ(reader.imu_span().max_gap_ns, max_gap);

  std::size_t image_k = 0, imu_j = 0;
  for (const SequenceEvent& e : ReadAll(&reader)) {
    if (e.is_image()) {
      ASSERT_LT(image_k, seq_.images.size());
      EXPECT_EQ(e.image.t_ns, seq_.image_t_ns[image_k]);
      EXPECT_EQ(e.image.index, image_k);
      EXPECT_EQ(e.image.path.filename(), std::to_string(seq_.image_t_ns[image_k]) + ".png");
      EXPECT_TRUE(SameImage(e.image.gray, seq_.images[image_k])) << "image " << image_k;
      ++image_k;
    } else {
      ASSERT_LT(imu_j, seq_.imu_samples.size());
      const imu::ImuSample& expected = seq_.imu_samples[imu_j];
      EXPECT_EQ(e.imu.t_ns, expected.t_ns);
      for (int i = 0; i < 3; ++i) {
        // The writer promises shortest round-trip text, so the doubles come back exactly
        // (stronger than the 1e-9 relative the format needs).
        EXPECT_EQ(e.imu.gyro_b[i], expected.gyro_b[i]) << "sample " << imu_j;
        EXPECT_EQ(e.imu.accel_b[i], expected.accel_b[i]) << "sample " << imu_j;
      }
      ++imu_j;
    }
  }
  EXPECT_EQ(image_k, seq_.images.size());
  EXPECT_EQ(imu_j, seq_.imu_samples.size());

  ASSERT_TRUE(reader.has_ground_truth());
  const std::vector<GroundTruthState>& gt = reader.ground_truth();
  ASSERT_EQ(gt.size(), seq_.ground_truth.size());
  for (std::size_t i = 0; i < gt.size(); ++i) {
    EXPECT_EQ(gt[i].t_ns, seq_.ground_truth[i].t_ns);
    EXPECT_TRUE(gt[i].T_w_b.matrix().isApprox(seq_.ground_truth[i].T_w_b.matrix(), 1e-15));
    EXPECT_EQ(gt[i].v_w, seq_.ground_truth[i].v_w);
    EXPECT_EQ(gt[i].bias_gyro, seq_.ground_truth[i].bias_gyro);
    EXPECT_EQ(gt[i].bias_accel, seq_.ground_truth[i].bias_accel);
  }
}

// What `panoair run` warns about: an IMU starting after the first image, and a gap in it.
TEST_F(SequenceRoundTripTest, ImuSpanShowsALateStartAndAGap) {
  const std::filesystem::path csv = Dir() / "imu0" / "data.csv";
  std::vector<std::string> lines = testing::ReadLines(csv);
  ASSERT_GT(lines.size(), 12u);
  ASSERT_EQ(lines[0][0], '#');
  // Rows 1-5 go (the IMU then starts after the first image), and rows 8-10 (a gap of four
  // periods between rows 7 and 11).
  std::vector<std::string> kept{lines[0]};
  for (std::size_t k = 6; k < lines.size(); ++k) {
    if (k < 8 || k > 10) kept.push_back(lines[k]);
  }
  testing::WriteLines(csv, kept);
  SequenceReader reader(Dir());
  const auto& imu = seq_.imu_samples;  // row k is imu[k - 1]
  EXPECT_EQ(reader.num_imu_samples(), imu.size() - 8);
  EXPECT_EQ(reader.imu_span().first_t_ns, imu[5].t_ns);
  EXPECT_GT(reader.imu_span().first_t_ns, reader.image_timestamps().front());
  EXPECT_EQ(reader.imu_span().last_t_ns, imu.back().t_ns);
  EXPECT_EQ(reader.imu_span().max_gap_ns, imu[10].t_ns - imu[6].t_ns);
}

TEST_F(SequenceRoundTripTest, FilesFollowTheSpec) {
  const std::vector<std::string> cam = testing::ReadLines(Dir() / "cam0" / "data.csv");
  EXPECT_EQ(cam.at(0), "#timestamp [ns],filename");
  EXPECT_EQ(cam.at(1), "1403636579763555584,1403636579763555584.png");
  EXPECT_EQ(testing::ReadLines(Dir() / "imu0" / "data.csv").at(0),
            "#timestamp [ns],w_RS_S_x [rad s^-1],w_RS_S_y [rad s^-1],w_RS_S_z [rad s^-1],"
            "a_RS_S_x [m s^-2],a_RS_S_y [m s^-2],a_RS_S_z [m s^-2]");
  EXPECT_THAT(
      testing::ReadLines(Dir() / "state_groundtruth_estimate0" / "data.csv").at(0),
      ::testing::StartsWith("#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w []"));
}

TEST_F(SequenceRoundTripTest, EventsAreTheTimeOrderedMerge) {
  SequenceReader reader(Dir());
  const std::vector<SequenceEvent> events = ReadAll(&reader);
  ASSERT_EQ(events.size(), seq_.images.size() + seq_.imu_samples.size());
  // Expected: every IMU sample with t <= an image's t comes before that image, every later
  // one after it; equal timestamps put the IMU sample first.
  std::vector<std::pair<bool, core::TimestampNs>> expected;
  std::size_t j = 0;
  for (core::TimestampNs t_image : seq_.image_t_ns) {
    for (; j < seq_.imu_samples.size() && seq_.imu_samples[j].t_ns <= t_image; ++j) {
      expected.emplace_back(false, seq_.imu_samples[j].t_ns);
    }
    expected.emplace_back(true, t_image);
  }
  for (; j < seq_.imu_samples.size(); ++j) expected.emplace_back(false, seq_.imu_samples[j].t_ns);
  EXPECT_EQ(Signature(events), expected);

  // The fixture has equal IMU and image timestamps (even images); check one explicitly.
  const core::TimestampNs t_equal = seq_.image_t_ns[2];
  for (std::size_t i = 0; i < events.size(); ++i) {
    if (events[i].is_image() && events[i].t_ns() == t_equal) {
      ASSERT_GT(i, 0u);
      EXPECT_FALSE(events[i - 1].is_image());
      EXPECT_EQ(events[i - 1].t_ns(), t_equal);
    }
  }
}

TEST_F(SequenceRoundTripTest, StrideKeepsEveryThirdImageAndAllImu) {
  SequenceReader reader(Dir(), SequenceReaderOptions{.stride = 3});
  EXPECT_EQ(reader.num_images(), 10u);
  EXPECT_EQ(reader.num_strided_images(), 4u);
  std::vector<std::size_t> image_indices;
  std::size_t imu_count = 0;
  core::TimestampNs last_t = 0;
  for (const SequenceEvent& e : ReadAll(&reader)) {
    EXPECT_GE(e.t_ns(), last_t);
    last_t = e.t_ns();
    if (e.is_image()) {
      image_indices.push_back(e.image.index);
      EXPECT_EQ(e.image.t_ns, seq_.image_t_ns[e.image.index]);
      EXPECT_TRUE(SameImage(e.image.gray, seq_.images[e.image.index]));
    } else {
      ++imu_count;
    }
  }
  EXPECT_EQ(image_indices, (std::vector<std::size_t>{0, 3, 6, 9}));
  EXPECT_EQ(imu_count, seq_.imu_samples.size());
}

// Decoding ahead on another thread changes nothing a reader sees: the same events and pixels
// at stride 1 and 3, from the start and after seeks back and forth.
TEST_F(SequenceRoundTripTest, PrefetchingDeliversTheSameEventsAndImages) {
  for (int stride : {1, 3}) {
    SequenceReader plain(Dir(), SequenceReaderOptions{.stride = stride});
    SequenceReader ahead(Dir(), SequenceReaderOptions{.stride = stride, .prefetch_images = 2});
    for (std::size_t seek : {0u, 4u, 1u, 10u}) {
      plain.SeekToImage(seek);
      ahead.SeekToImage(seek);
      const std::vector<SequenceEvent> expected = ReadAll(&plain);
      const std::vector<SequenceEvent> got = ReadAll(&ahead);
      ASSERT_EQ(Signature(got), Signature(expected)) << "stride " << stride << " seek " << seek;
      for (std::size_t i = 0; i < got.size(); ++i) {
        if (!got[i].is_image()) continue;
        EXPECT_EQ(got[i].image.index, expected[i].image.index);
        EXPECT_TRUE(SameImage(got[i].image.gray, expected[i].image.gray));
      }
    }
  }
}

TEST_F(SequenceRoundTripTest, SeekGivesTheTailOfAFullRead) {
  SequenceReader reader(Dir());
  const std::vector<SequenceEvent> full = ReadAll(&reader);
  for (std::size_t k : {0u, 1u, 4u, 9u, 10u}) {
    reader.SeekToImage(k);
    const auto tail = Signature(ReadAll(&reader));
    // In a full read, what follows image k-1.
    std::size_t start = 0;
    if (k > 0) {
      while (!(full[start].is_image() && full[start].image.index == k - 1)) ++start;
      ++start;
    }
    const auto full_signature = Signature(full);
    EXPECT_EQ(tail, decltype(tail)(full_signature.begin() + start, full_signature.end()))
        << "seek to " << k;
  }
  EXPECT_THROW(reader.SeekToImage(11), std::out_of_range);
  reader.Rewind();
  EXPECT_EQ(Signature(ReadAll(&reader)), Signature(full));
}

TEST_F(SequenceRoundTripTest, WindowsLineEndingsAndSpacesAreAccepted) {
  for (const char* csv :
       {"cam0/data.csv", "imu0/data.csv", "state_groundtruth_estimate0/data.csv"}) {
    std::vector<std::string> lines = testing::ReadLines(Dir() / csv);
    for (std::string& line : lines) {
      for (std::size_t pos = line.find(','); pos != std::string::npos;
           pos = line.find(',', pos + 2)) {
        line.insert(pos + 1, " ");
      }
    }
    lines.push_back("");  // a blank trailing line
    testing::WriteLines(Dir() / csv, lines, "\r\n");
  }
  testing::WriteLines(Dir() / "cam0" / "sensor.yaml",
                      testing::ReadLines(Dir() / "cam0" / "sensor.yaml"), "\r\n");
  SequenceReader reader(Dir());
  EXPECT_THAT(reader.image_timestamps(), ElementsAreArray(seq_.image_t_ns));
  std::size_t images = 0, imu = 0;
  for (const SequenceEvent& e : ReadAll(&reader)) {
    if (e.is_image()) {
      EXPECT_TRUE(SameImage(e.image.gray, seq_.images[images++]));
    } else {
      EXPECT_EQ(e.imu.accel_b, seq_.imu_samples[imu++].accel_b);
    }
  }
  EXPECT_EQ(images, seq_.images.size());
  EXPECT_EQ(imu, seq_.imu_samples.size());
  EXPECT_EQ(reader.ground_truth().size(), seq_.ground_truth.size());
}

TEST(SequenceWriterTest, ColourImagesAreReadAsGray) {
  TempDir tmp;
  SmallSequence seq = MakeSmallSequence();
  cv::Mat bgr(testing::kHeight, testing::kWidth, CV_8UC3);
  cv::randu(bgr, 0, 256);
  {
    SequenceWriter writer(tmp.path() / "seq", seq.camera, seq.imu);
    writer.AddImage(100, bgr);
    writer.AddImu(seq.imu_samples[0]);
  }  // the destructor closes the files
  SequenceReader reader(tmp.path() / "seq");
  EXPECT_FALSE(reader.has_ground_truth());
  EXPECT_TRUE(reader.ground_truth().empty());
  cv::Mat expected;
  cv::cvtColor(bgr, expected, cv::COLOR_BGR2GRAY);
  EXPECT_TRUE(SameImage(reader.LoadImage(0), expected));
}

TEST(SequenceWriterTest, RejectsMisuse) {
  TempDir tmp;
  SmallSequence seq = MakeSmallSequence();
  SequenceWriter writer(tmp.path(), seq.camera, seq.imu);  // an empty folder is fine
  writer.AddImage(100, seq.images[0]);
  EXPECT_THROW(writer.AddImage(100, seq.images[1]), std::invalid_argument);
  EXPECT_THROW(writer.AddImage(200, cv::Mat(8, 16, CV_8UC1)), std::invalid_argument);
  EXPECT_THROW(writer.AddImage(200, cv::Mat(testing::kHeight, testing::kWidth, CV_16UC1)),
               std::invalid_argument);
  writer.AddImu(seq.imu_samples[1]);
  EXPECT_THROW(writer.AddImu(seq.imu_samples[0]), std::invalid_argument);
  writer.Close();
  EXPECT_THROW(writer.AddImu(seq.imu_samples[2]), std::logic_error);
  // A folder with content is never overwritten.
  EXPECT_THROW(SequenceWriter another(tmp.path(), seq.camera, seq.imu), core::InputError);
}

TEST(SequenceWriterTest, ImagesOnlyRewritesTheImageListAndKeepsTheRest) {
  TempDir tmp;
  SmallSequence seq = MakeSmallSequence();
  const std::filesystem::path dir = tmp.path() / "seq";
  {
    SequenceWriter writer(dir, seq.camera, seq.imu);
    writer.AddImage(100, seq.images[0]);
    writer.AddImage(200, seq.images[1]);
    for (const imu::ImuSample& s : seq.imu_samples) writer.AddImu(s);
    writer.Flush();
    std::ifstream csv(dir / "imu0" / "data.csv");
    std::size_t lines = 0;
    for (std::string line; std::getline(csv, line);) ++lines;
    EXPECT_EQ(lines, seq.imu_samples.size() + 1) << "every row on disk before Close";
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "cam0" / "data" / "100.tmp.png"))
      << "renamed into place";
  std::ofstream(dir / "cam0" / "data" / "300.tmp.png") << "cut short";
  {
    SequenceWriter writer(dir, seq.camera, SequenceWriter::ImagesOnly{});
    EXPECT_FALSE(std::filesystem::exists(dir / "cam0" / "data" / "300.tmp.png"));
    writer.AddExistingImage(100);
    EXPECT_THROW(writer.AddExistingImage(100), std::invalid_argument) << "not increasing";
    EXPECT_THROW(writer.AddExistingImage(150), std::logic_error) << "no such file";
    writer.AddImage(300, seq.images[2]);
    EXPECT_THROW(writer.AddImu(seq.imu_samples[0]), std::logic_error);
    EXPECT_THROW(writer.AddGroundTruth(seq.ground_truth[0]), std::logic_error);
  }
  // 200 was not listed again: the reader sees 100 and 300, and every IMU sample.
  SequenceReader reader(dir);
  ASSERT_EQ(reader.num_images(), 2u);
  EXPECT_EQ(reader.image_timestamps()[1], 300);
  EXPECT_TRUE(SameImage(reader.LoadImage(1), seq.images[2]));
  EXPECT_EQ(reader.num_imu_samples(), seq.imu_samples.size());
  EXPECT_THROW(SequenceWriter(tmp.path() / "none", seq.camera, SequenceWriter::ImagesOnly{}),
               core::InputError);
}

}  // namespace
}  // namespace panoair::io
