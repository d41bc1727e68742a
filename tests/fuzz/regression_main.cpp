// regression_main.cpp — the fuzz targets without libFuzzer: runs every file
// of the directories (or the files) named on the command line through
// LLVMFuzzerTestOneInput once, in name order, so that the seed corpus and
// the kept crashing inputs are regression tests in every host build (GCC,
// release and sanitize). A violated contract traps (fuzz_support.hpp) and
// a sanitizer aborts, so the test fails on the input that broke it; the
// file being run is printed first. Files whose name starts with '.' are
// skipped (.gitkeep). Exit 0 when every input ran; 1 on a missing path or
// an unreadable file; 2 on no input at all unless --allow-empty.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <system_error>
#include <vector>

#include "fuzz_support.hpp"

namespace fs = std::filesystem;

namespace {

bool hidden(const fs::path& p) { return p.filename().string().rfind('.', 0) == 0; }

bool collect(const fs::path& arg, std::vector<fs::path>& files) {
  std::error_code ec;
  if (fs::is_directory(arg, ec)) {
    std::vector<fs::path> found;
    for (const auto& e : fs::directory_iterator(arg, ec)) {
      if (e.is_regular_file() && !hidden(e.path())) { found.push_back(e.path()); }
    }
    std::sort(found.begin(), found.end());
    files.insert(files.end(), found.begin(), found.end());
    return !ec;
  }
  if (fs::is_regular_file(arg, ec)) {
    files.push_back(arg);
    return true;
  }
  std::fprintf(stderr, "regression driver: no such file or directory: %s\n", arg.string().c_str());
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  bool allow_empty = false;
  std::vector<fs::path> files;
  bool ok = true;
  for (int i = 1; i < argc; ++i) {
    if (std::strcmp(argv[i], "--allow-empty") == 0) {
      allow_empty = true;
      continue;
    }
    ok = collect(argv[i], files) && ok;
  }
  if (!ok) { return 1; }
  for (const fs::path& f : files) {
    std::ifstream in(f, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "regression driver: cannot read %s\n", f.string().c_str());
      return 1;
    }
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stderr, "running %s (%zu bytes)\n", f.string().c_str(), bytes.size());
    std::fflush(stderr);
    // A heap block of exactly the file's size, so that ASan sees a read past its end.
    const std::unique_ptr<std::uint8_t[]> copy(new std::uint8_t[bytes.empty() ? 1U : bytes.size()]);
    std::copy(bytes.begin(), bytes.end(), copy.get());
    (void)LLVMFuzzerTestOneInput(copy.get(), bytes.size());
  }
  std::printf("%zu inputs ran\n", files.size());
  if (files.empty() && !allow_empty) { return 2; }
  return 0;
}
