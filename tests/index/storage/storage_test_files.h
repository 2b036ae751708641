// File helpers for the storage tests that damage real data directories.
#ifndef RADISH_TESTS_INDEX_STORAGE_STORAGE_TEST_FILES_H_
#define RADISH_TESTS_INDEX_STORAGE_STORAGE_TEST_FILES_H_

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"
#include "gtest/gtest.h"
#include "index/storage/log_format.h"

namespace radish::index::testing {

// A fresh directory path for the running test (not created).
inline std::string TestDir(const std::string& prefix) {
  const std::string dir =
      (std::filesystem::temp_directory_path() /
       absl::StrCat(
           prefix, "-", ::getpid(), "-",
           ::testing::UnitTest::GetInstance()->current_test_info()->name()))
          .string();
  std::filesystem::remove_all(dir);
  return dir;
}

inline std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

inline void WriteAll(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

inline void FlipByte(const std::string& path, size_t at) {
  std::string bytes = ReadAll(path);
  ASSERT_LT(at, bytes.size());
  bytes[at] = static_cast<char>(bytes[at] ^ 0x5a);
  WriteAll(path, bytes);
}

// Every file of `dir` by name; the data files only (not the LOCK, whose pid
// each open rewrites) unless `with_lock`.
inline std::map<std::string, std::string> DirFiles(const std::string& dir,
                                                   bool with_lock = false) {
  std::map<std::string, std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (!with_lock && name == log_format::kLockFileName) continue;
    files[name] = ReadAll(e.path().string());
  }
  return files;
}

inline std::string LogName(uint64_t gen) {
  return log_format::FileName(log_format::FileKind::kLog, gen);
}
inline std::string SnapName(uint64_t gen) {
  return log_format::FileName(log_format::FileKind::kSnapshot, gen);
}

}  // namespace radish::index::testing

#endif  // RADISH_TESTS_INDEX_STORAGE_STORAGE_TEST_FILES_H_
