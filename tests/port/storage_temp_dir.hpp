// tests/port/storage_temp_dir.hpp — a fresh directory for a file-store test
// under IWPGPE_STORAGE_TEST_DIR (the build tree: a real file system, so
// fsync is real), removed with its content when the test ends.
#pragma once

#include <catch2/catch.hpp>

#include <cstdlib>
#include <filesystem>
#include <string>
#include <system_error>

namespace storage_test {

struct TempDir {
  std::string path;
  TempDir() {
    std::string tmpl = std::string(IWPGPE_STORAGE_TEST_DIR) + "/file-store-XXXXXX";
    REQUIRE(::mkdtemp(tmpl.data()) != nullptr);
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string file(const char* name) const { return path + "/" + name; }
};

}  // namespace storage_test
