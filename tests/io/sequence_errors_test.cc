// Broken copies of a good sequence: each must fail with a core::InputError that names the file,
// the line where there is one, and what was expected; never a crash or another exception.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include "error_matchers.h"
#include "io/sequence_reader.h"
#include "test_sequence.h"

namespace panoair::io {
namespace {

namespace fs = std::filesystem;
using ::testing::AllOf;
using ::testing::HasSubstr;
using testing::InputErrorOf;
using testing::ReadLines;
using testing::WriteLines;

class SequenceErrorsTest : public ::testing::Test {
 protected:
  void SetUp() override { testing::WriteSequence(Dir(), seq_); }
  fs::path Dir() const { return tmp_.path() / "seq"; }
  fs::path CamCsv() const { return Dir() / "cam0" / "data.csv"; }
  fs::path ImuCsv() const { return Dir() / "imu0" / "data.csv"; }
  fs::path Png(std::size_t k) const {
    return Dir() / "cam0" / "data" / (std::to_string(seq_.image_t_ns[k]) + ".png");
  }
  // Replaces line `line` (1-based, as in the messages) of a text file.
  void SetLine(const fs::path& file, std::size_t line, const std::string& text) {
    std::vector<std::string> lines = ReadLines(file);
    ASSERT_LE(line, lines.size());
    lines[line - 1] = text;
    WriteLines(file, lines);
  }
  std::string GetLine(const fs::path& file, std::size_t line) {
    return ReadLines(file).at(line - 1);
  }
  std::string OpenError() {
    return InputErrorOf([&] { SequenceReader reader(Dir()); });
  }

  testing::TempDir tmp_;
  testing::SmallSequence seq_ = testing::MakeSmallSequence();
};

TEST_F(SequenceErrorsTest, TheGoodCopyOpens) { EXPECT_NO_THROW(SequenceReader reader(Dir())); }

TEST_F(SequenceErrorsTest, MissingFolder) {
  EXPECT_THAT(InputErrorOf([&] { SequenceReader reader(tmp_.path() / "nope"); }),
              AllOf(HasSubstr("nope"), HasSubstr("sequence folder not found")));
}

TEST_F(SequenceErrorsTest, EachMissingRequiredFileIsNamed) {
  for (const char* name :
       {"cam0/sensor.yaml", "cam0/data.csv", "imu0/sensor.yaml", "imu0/data.csv"}) {
    const fs::path file = Dir() / name;
    const std::string kept = testing::ReadText(file);
    fs::remove(file);
    EXPECT_THAT(OpenError(), AllOf(HasSubstr(name), HasSubstr("file not found"))) << name;
    testing::WriteText(file, kept);
  }
  EXPECT_NO_THROW(SequenceReader reader(Dir()));
}

TEST_F(SequenceErrorsTest, ImuRowWithAMissingColumn) {
  std::string row = GetLine(ImuCsv(), 4);
  SetLine(ImuCsv(), 4, row.substr(0, row.rfind(',')));
  EXPECT_THAT(OpenError(),
              AllOf(HasSubstr("imu0/data.csv:4:"), HasSubstr("expected 7 comma-separated values"),
                    HasSubstr("found 6")));
}

TEST_F(SequenceErrorsTest, ImageRowWithAMissingColumn) {
  std::string row = GetLine(CamCsv(), 3);
  SetLine(CamCsv(), 3, row.substr(0, row.find(',')));
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("cam0/data.csv:3:"),
                                 HasSubstr("expected 2 comma-separated values (timestamp [ns], "
                                           "filename), found 1")));
}

TEST_F(SequenceErrorsTest, NonNumericImuField) {
  std::string row = GetLine(ImuCsv(), 5);
  const std::size_t first = row.find(','), second = row.find(',', first + 1),
                    third = row.find(',', second + 1);
  row.replace(second + 1, third - second - 1, "abc");
  SetLine(ImuCsv(), 5, row);
  EXPECT_THAT(OpenError(),
              AllOf(HasSubstr("imu0/data.csv:5:"), HasSubstr("w_RS_S_y"), HasSubstr("'abc'")));
}

TEST_F(SequenceErrorsTest, TimestampWrittenAsADouble) {
  SetLine(CamCsv(), 2, "1.403636579763555584e18," + std::to_string(seq_.image_t_ns[0]) + ".png");
  EXPECT_THAT(OpenError(),
              AllOf(HasSubstr("cam0/data.csv:2:"), HasSubstr("integer timestamp in nanoseconds"),
                    HasSubstr("'1.403636579763555584e18'")));
}

TEST_F(SequenceErrorsTest, TimestampBeyondInt64) {
  std::string row = GetLine(ImuCsv(), 2);
  SetLine(ImuCsv(), 2, "99999999999999999999" + row.substr(row.find(',')));
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("imu0/data.csv:2:"), HasSubstr("integer timestamp")));
}

TEST_F(SequenceErrorsTest, NonIncreasingImuTimestamps) {
  const std::string row6 = GetLine(ImuCsv(), 6);
  SetLine(ImuCsv(), 6, GetLine(ImuCsv(), 7));
  SetLine(ImuCsv(), 7, row6);
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("imu0/data.csv:7:"),
                                 HasSubstr("expected timestamps to increase strictly")));
}

TEST_F(SequenceErrorsTest, RepeatedImageTimestamp) {
  SetLine(CamCsv(), 4, GetLine(CamCsv(), 3));
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("cam0/data.csv:4:"), HasSubstr("increase strictly")));
}

TEST_F(SequenceErrorsTest, FirstImageOfTheWrongSize) {
  cv::imwrite(Png(0).string(), cv::Mat(2 * testing::kHeight, 2 * testing::kWidth, CV_8UC1));
  EXPECT_THAT(OpenError(), AllOf(HasSubstr(Png(0).filename().string()),
                                 HasSubstr("expected a 32x16 image"), HasSubstr("found 64x32")));
}

// Prefetching (decoding ahead on another thread) reports the same error at the same image.
TEST_F(SequenceErrorsTest, LaterImageOfTheWrongSizeFailsWhenLoaded) {
  cv::imwrite(Png(5).string(), cv::Mat(testing::kHeight, testing::kWidth + 2, CV_8UC1));
  for (int prefetch : {0, 3}) {
    SequenceReader reader(Dir(), SequenceReaderOptions{.prefetch_images = prefetch});
    SequenceEvent event;  // only the first image is decoded up front
    std::size_t images = 0;
    const std::string message = InputErrorOf([&] {
      while (reader.Next(&event)) images += event.is_image();
    });
    EXPECT_THAT(message, AllOf(HasSubstr(Png(5).filename().string()),
                               HasSubstr("expected a 32x16 image"), HasSubstr("found 34x16")))
        << "prefetch " << prefetch;
    EXPECT_EQ(images, 5u) << "images 0..4 came through, prefetch " << prefetch;
  }
}

TEST_F(SequenceErrorsTest, MissingImageFileNamesTheRow) {
  fs::remove(Png(4));
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("cam0/data.csv:6:"),
                                 HasSubstr(Png(4).filename().string()), HasSubstr("not found")));
}

TEST_F(SequenceErrorsTest, ImageNameLeavingTheDataFolder) {
  SetLine(CamCsv(), 2, std::to_string(seq_.image_t_ns[0]) + ",../sensor.yaml");
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("cam0/data.csv:2:"),
                                 HasSubstr("expected a file name inside cam0/data/")));
}

TEST_F(SequenceErrorsTest, UndecodableOrSixteenBitImage) {
  testing::WriteText(Png(0), "not a png at all");
  EXPECT_THAT(OpenError(),
              AllOf(HasSubstr(Png(0).filename().string()), HasSubstr("cannot decode")));
  cv::imwrite(Png(0).string(), cv::Mat(testing::kHeight, testing::kWidth, CV_16UC1, 1000));
  EXPECT_THAT(OpenError(), HasSubstr("expected an 8-bit gray or BGR image"));
}

TEST_F(SequenceErrorsTest, UnknownCameraModel) {
  ASSERT_TRUE(testing::ReplaceInFile(Dir() / "cam0" / "sensor.yaml",
                                     "camera_model: equirectangular", "camera_model: fisheye"));
  EXPECT_THAT(OpenError(),
              AllOf(HasSubstr("cam0/sensor.yaml:3:"), HasSubstr("unknown camera model 'fisheye'")));
}

TEST_F(SequenceErrorsTest, NonOrthonormalCameraTransform) {
  const fs::path yaml = Dir() / "cam0" / "sensor.yaml";
  std::string text = testing::ReadText(yaml);
  text.erase(text.find("T_BS:"));
  testing::WriteText(yaml, text +
                               "T_BS:\n  cols: 4\n  rows: 4\n  data: [1, 0.1, 0, 0, 0, 1, 0, "
                               "0, 0, 0, 1, 0, 0, 0, 0, 1]\n");
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("cam0/sensor.yaml:"), HasSubstr("T_BS.data"),
                                 HasSubstr("orthonormal")));
}

TEST_F(SequenceErrorsTest, UnknownYamlKeyNamesKeyAndLine) {
  const fs::path yaml = Dir() / "imu0" / "sensor.yaml";
  const std::size_t lines = ReadLines(yaml).size();
  testing::WriteText(yaml, testing::ReadText(yaml) + "gyroscope_bias: 0.1\n");
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("imu0/sensor.yaml:" + std::to_string(lines + 1) + ":"),
                                 HasSubstr("unknown key 'gyroscope_bias'")));
}

TEST_F(SequenceErrorsTest, EmptyFiles) {
  WriteLines(ImuCsv(), {ReadLines(ImuCsv()).front()});
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("imu0/data.csv"), HasSubstr("at least one IMU row")));
  testing::WriteText(Dir() / "cam0" / "sensor.yaml", "");
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("cam0/sensor.yaml"),
                                 HasSubstr("camera_model: required key is missing")));
}

TEST_F(SequenceErrorsTest, BinaryJunkInACsv) {
  testing::WriteText(CamCsv(), std::string("#timestamp [ns],filename\n\x01\x00\xff,\x00\n", 31));
  EXPECT_THAT(OpenError(), AllOf(HasSubstr("cam0/data.csv:2:"), HasSubstr("integer timestamp")));
}

TEST_F(SequenceErrorsTest, BrokenGroundTruthFailsWhenRead) {
  const fs::path gt = Dir() / "state_groundtruth_estimate0" / "data.csv";
  std::string row = GetLine(gt, 3);
  SetLine(gt, 3, row.substr(0, row.rfind(',')));  // 16 columns
  SequenceReader reader(Dir());                   // ground truth is optional and read lazily
  ASSERT_TRUE(reader.has_ground_truth());
  EXPECT_THAT(InputErrorOf([&] { reader.ground_truth(); }),
              AllOf(HasSubstr("state_groundtruth_estimate0/data.csv:3:"), HasSubstr("found 16")));
}

}  // namespace
}  // namespace panoair::io
