// csv_rows.cpp — see csv_rows.hpp.
#include "csv_rows.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

namespace iwpgpe_targets {

bool truncate_csv(const std::string& path, std::uint32_t rows, std::string& error) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    error = "cannot read " + path + " to resume its rows";
    return false;
  }
  // Bytes of the header and the first `rows` complete lines.
  std::uint64_t keep = 0;
  std::string line;
  std::uint32_t lines = 0;
  while (lines < rows + 1U && std::getline(in, line)) {
    if (in.eof()) { break; }  // a last line without its newline is not complete
    keep += line.size() + 1U;
    ++lines;
  }
  if (lines != rows + 1U) {
    error = path + " has fewer rows than the checkpoint accounts for";
    return false;
  }
  in.close();
  if (::truncate(path.c_str(), static_cast<off_t>(keep)) != 0) {
    error = "cannot cut " + path + ": " + std::strerror(errno);
    return false;
  }
  return true;
}

}  // namespace iwpgpe_targets
