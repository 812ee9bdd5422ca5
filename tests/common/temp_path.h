#pragma once

#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <string>
#include <system_error>

namespace panoair::tests {

/// The folder under the system temp directory that holds every path UniqueTempPath gives this
/// process, removed with all it holds when the process exits normally: the tests leave nothing
/// behind in /tmp (a crashed test leaves its folder for inspection).
class ProcessTempRoot {
 public:
  ProcessTempRoot()
      : path_(std::filesystem::temp_directory_path() /
              ("panoair_tests_" + std::to_string(::getpid()))) {
    std::filesystem::create_directories(path_);
  }
  ~ProcessTempRoot() {
    std::error_code ignored;  // nothing to report to at exit
    std::filesystem::remove_all(path_, ignored);
  }
  ProcessTempRoot(const ProcessTempRoot&) = delete;
  ProcessTempRoot& operator=(const ProcessTempRoot&) = delete;

  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// A path that no other test process uses: ctest runs every test of a binary as its own
/// process, in parallel, so a fixed name would be shared (one test removing the folder another
/// is writing). It lies in this process's ProcessTempRoot, named by the prefix and a counter.
inline std::filesystem::path UniqueTempPath(const std::string& prefix) {
  static ProcessTempRoot root;
  static std::atomic<int> counter{0};
  return root.path() / (prefix + "_" + std::to_string(counter++));
}

}  // namespace panoair::tests
