// End to end: simulate a short sequence into a temporary folder and read it back with the
// project's own sequence reader.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "common/temp_path.h"
#include "core/error.h"
#include "io/sequence_reader.h"
#include "sim/imu_simulator.h"
#include "sim/scenario.h"
#include "sim/simulator.h"

namespace panoair::sim {
namespace {

namespace fs = std::filesystem;

const fs::path kShortLoop = fs::path(PANOAIR_SOURCE_DIR) / "scenarios" / "test" / "short_loop.yaml";

fs::path FreshDir(const std::string& name) {
  const fs::path dir = panoair::tests::UniqueTempPath("panoair_sim_e2e_" + name);
  fs::remove_all(dir);
  return dir;
}

std::string ReadAll(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The short loop cut to 2 s (duration scale 0.1), at a small resolution, rolling shutter.
Scenario TwoSeconds(std::optional<std::uint64_t> seed = std::nullopt) {
  Scenario s = LoadScenario(kShortLoop, 0.1, seed);
  s.render.width = 128;
  s.render.height = 64;
  s.render.shutter = "rolling";
  s.render.line_delay_s = 2e-4;
  return s;
}

TEST(SimulatorE2eTest, WritesASequenceTheReaderAccepts) {
  const Scenario scenario = TwoSeconds();
  ASSERT_DOUBLE_EQ(scenario.duration_s(), 2.0);
  const Simulator sim(scenario);
  const fs::path dir = FreshDir("read");
  std::size_t last_done = 0, calls = 0;
  sim.Write(dir, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(done, last_done + 1);
    EXPECT_EQ(total, sim.image_offsets_ns().size());
    last_done = done;
    ++calls;
  });
  EXPECT_EQ(calls, sim.image_offsets_ns().size());

  io::SequenceReader reader(dir);
  EXPECT_EQ(reader.num_imu_samples(), 2001u);
  ASSERT_EQ(reader.num_images(), sim.image_offsets_ns().size());
  EXPECT_GE(reader.num_images(), 55u);  // 30 Hz for 2 s, less the exposure at either end
  for (std::size_t k = 0; k < reader.num_images(); ++k) {
    EXPECT_EQ(reader.image_timestamps()[k], scenario.start_time_ns + sim.image_offsets_ns()[k]);
  }
  EXPECT_EQ(reader.camera().width, 128);
  EXPECT_EQ(reader.camera().height, 64);
  EXPECT_EQ(reader.camera().shutter, "rolling");
  EXPECT_DOUBLE_EQ(reader.camera().line_delay_s, 2e-4);
  EXPECT_LT((reader.camera().T_b_c.matrix() - scenario.rig.T_b_c.matrix()).norm(), 1e-9);
  EXPECT_DOUBLE_EQ(reader.imu().noise.gyroscope_noise_density, 8.29e-5);
  EXPECT_DOUBLE_EQ(reader.imu().noise.rate_hz, 1000.0);

  // Every event in time order, each image decoded at the configured size.
  io::SequenceEvent event;
  std::size_t images = 0, imu = 0;
  core::TimestampNs last = 0;
  double mean_intensity = 0.0;
  while (reader.Next(&event)) {
    EXPECT_GE(event.t_ns(), last);
    last = event.t_ns();
    if (event.is_image()) {
      ++images;
      ASSERT_EQ(event.image.gray.cols, 128);
      ASSERT_EQ(event.image.gray.rows, 64);
      mean_intensity += cv::mean(event.image.gray)[0];
    } else {
      ++imu;
    }
  }
  EXPECT_EQ(images, reader.num_images());
  EXPECT_EQ(imu, 2001u);
  mean_intensity /= images;
  EXPECT_GT(mean_intensity, 20.0) << "cloudy daylight, not a black image";

  // The ground truth is the trajectory, at the IMU times, with the biases in the samples.
  ASSERT_TRUE(reader.has_ground_truth());
  const std::vector<io::GroundTruthState>& gt = reader.ground_truth();
  ASSERT_EQ(gt.size(), 2001u);
  for (std::size_t k = 0; k < gt.size(); k += 97) {
    EXPECT_EQ(gt[k].t_ns, scenario.start_time_ns + static_cast<std::int64_t>(k) * 1'000'000);
    const TrajectoryState truth = sim.trajectory().Evaluate(k * 1e-3);
    EXPECT_LT((gt[k].T_w_b.translation() - truth.p_w).norm(), 1e-9);
    EXPECT_LT((gt[k].T_w_b.so3().Inverse() * truth.R_w_b).Angle(), 1e-9);
    EXPECT_LT((gt[k].v_w - truth.v_w).norm(), 1e-9);
  }
  EXPECT_GT(gt.front().bias_gyro.norm(), 1e-4) << "non-zero initial biases";
  EXPECT_GT(gt.front().bias_accel.norm(), 1e-3);
  EXPECT_NE(gt.front().bias_gyro, gt.back().bias_gyro) << "the biases walk";
}

TEST(SimulatorE2eTest, DeterministicForASeed) {
  const fs::path a = FreshDir("seed_a"), b = FreshDir("seed_b"), c = FreshDir("seed_c");
  Simulator(TwoSeconds()).Write(a);
  Simulator(TwoSeconds()).Write(b);
  Simulator(TwoSeconds(8)).Write(c);
  for (const char* file : {"imu0/data.csv", "cam0/data.csv", "state_groundtruth_estimate0/data.csv",
                           "cam0/sensor.yaml", "imu0/sensor.yaml"}) {
    EXPECT_EQ(ReadAll(a / file), ReadAll(b / file)) << file;
  }
  io::SequenceReader ra(a), rb(b), rc(c);
  for (std::size_t k : {std::size_t{0}, ra.num_images() / 2, ra.num_images() - 1}) {
    EXPECT_EQ(cv::norm(ra.LoadImage(k), rb.LoadImage(k), cv::NORM_INF), 0.0) << "image " << k;
  }
  EXPECT_NE(ReadAll(a / "imu0/data.csv"), ReadAll(c / "imu0/data.csv")) << "another seed";
}

// Every file of a sequence folder, by path relative to it, with its bytes.
std::map<std::string, std::string> AllFiles(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files[fs::relative(e.path(), dir).string()] = ReadAll(e.path());
  }
  return files;
}

TEST(SimulatorE2eTest, ResumeFinishesAnInterruptedWriteByteForByte) {
  const Scenario scenario = TwoSeconds();
  const Simulator sim(scenario);
  const fs::path whole = FreshDir("resume_whole"), cut = FreshDir("resume_cut");
  sim.Write(whole);
  sim.Write(cut);
  // Interrupt `cut`: the second half of its images gone, one image cut short, a half-written
  // temporary file, and the image list stopped mid-line.
  const std::size_t n = sim.image_offsets_ns().size(), half = n / 2;
  const auto image = [&](const fs::path& dir, std::size_t k) {
    return dir / "cam0" / "data" /
           (std::to_string(scenario.start_time_ns + sim.image_offsets_ns()[k]) + ".png");
  };
  for (std::size_t k = half; k < n; ++k) fs::remove(image(cut, k));
  const std::string short_image = ReadAll(image(cut, 3));
  std::ofstream(image(cut, 3), std::ios::binary) << short_image.substr(0, short_image.size() / 2);
  std::ofstream(fs::path(image(cut, half)).replace_extension(".tmp.png")) << "partial";
  const std::string list = ReadAll(cut / "cam0" / "data.csv");
  std::ofstream(cut / "cam0" / "data.csv", std::ios::binary) << list.substr(0, list.size() / 3);

  std::size_t last_done = 0;
  const std::size_t kept = sim.Resume(cut, [&](std::size_t done, std::size_t total) {
    EXPECT_EQ(done, last_done + 1);
    EXPECT_EQ(total, n);
    last_done = done;
  });
  EXPECT_EQ(kept, half - 1) << "all but the cut-short image of the first half";
  EXPECT_EQ(last_done, n);
  const std::map<std::string, std::string> a = AllFiles(whole), b = AllFiles(cut);
  EXPECT_EQ(a.size(), b.size()) << "no file more or less";
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(b.at(name) == bytes) << name << " differs";
  }
  // A finished folder resumes to itself, keeping every image.
  EXPECT_EQ(sim.Resume(cut), n);
  EXPECT_TRUE(AllFiles(cut) == a);
}

TEST(SimulatorE2eTest, ResumeRefusesAFolderOfAnotherSequenceAndLeavesItAlone) {
  const fs::path dir = FreshDir("resume_other");
  Simulator(TwoSeconds()).Write(dir);
  const std::map<std::string, std::string> before = AllFiles(dir);
  // Another seed: the IMU noise differs from the first sample on.
  try {
    Simulator(TwoSeconds(8)).Resume(dir);
    ADD_FAILURE() << "another seed resumed";
  } catch (const core::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("imu0/data.csv:2:"), std::string::npos) << e.what();
  }
  // Night lighting: IMU and ground truth are the same; the longer exposure moves the image
  // times, and at the same exposure the images differ.
  Scenario night = TwoSeconds();
  night.render.lighting = "night";
  for (const char* expected : {"not an image time", "differs from this scenario's render"}) {
    try {
      Simulator(night).Resume(dir);
      ADD_FAILURE() << "night lighting resumed";
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(".png: "), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
    night.render.exposure_s = 0.004;  // the cloudy preset's
  }
  const std::map<std::string, std::string> after = AllFiles(dir);
  EXPECT_EQ(after.size(), before.size());
  for (const auto& [name, bytes] : before) {
    EXPECT_TRUE(after.count(name) && after.at(name) == bytes) << name << " changed";
  }
  EXPECT_FALSE(fs::exists(fs::path(dir).concat(".resume-check"))) << "scratch folder removed";
}

TEST(SimulatorE2eTest, ImagesFromARenderWithAnotherImuSeedEqualAWholeWrite) {
  const fs::path render = FreshDir("from_render"), taken = FreshDir("from_taken"),
                 whole = FreshDir("from_whole");
  Simulator(TwoSeconds()).Write(render);
  Scenario other_imu = TwoSeconds();
  other_imu.imu_seed = 8;
  const Simulator sim(other_imu);
  EXPECT_EQ(sim.WriteWithImagesFrom(taken, render), sim.image_offsets_ns().size());
  sim.Write(whole);
  const std::map<std::string, std::string> a = AllFiles(whole), b = AllFiles(taken);
  EXPECT_EQ(a.size(), b.size()) << "no file more or less";
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(b.at(name) == bytes) << name << " differs from a whole write";
  }
  EXPECT_NE(ReadAll(render / "imu0/data.csv"), ReadAll(taken / "imu0/data.csv"))
      << "another IMU realisation";
  // The trajectory is the seed's, not the IMU seed's: the true positions are the same.
  io::SequenceReader r_render(render), r_taken(taken);
  ASSERT_EQ(r_render.ground_truth().size(), r_taken.ground_truth().size());
  for (std::size_t i = 0; i < r_render.ground_truth().size(); i += 97) {
    EXPECT_EQ(r_render.ground_truth()[i].T_w_b.translation(),
              r_taken.ground_truth()[i].T_w_b.translation())
        << i;
    EXPECT_NE(r_render.ground_truth()[i].bias_accel, r_taken.ground_truth()[i].bias_accel) << i;
  }
}

TEST(SimulatorE2eTest, ImagesFromRefusesAnotherRenderAndLeavesNothingBehind) {
  const fs::path render = FreshDir("refuse_render"), out = FreshDir("refuse_out");
  Simulator(TwoSeconds()).Write(render);
  const auto refused = [&](const Scenario& scenario, const std::string& expected) {
    try {
      Simulator(scenario).WriteWithImagesFrom(out, render);
      ADD_FAILURE() << "taken: " << expected;
    } catch (const core::InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  // Another seed: another world and trajectory, so the last image differs.
  refused(TwoSeconds(8), ".png: differs from this scenario's render");
  EXPECT_FALSE(fs::exists(out));
  // Night lighting's longer exposure moves the image times: the first one is missing.
  Scenario night = TwoSeconds();
  night.render.lighting = "night";
  refused(night, ".png: missing: not a complete render");
  // A camera file that differs from what this scenario writes is found after the write; an
  // empty folder given as the output is left empty.
  std::ofstream(render / "cam0" / "sensor.yaml", std::ios::app) << "# edited\n";
  fs::create_directories(out);
  refused(TwoSeconds(), "cam0/sensor.yaml:");
  EXPECT_TRUE(fs::is_directory(out) && fs::is_empty(out));
}

}  // namespace
}  // namespace panoair::sim
