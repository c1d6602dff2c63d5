// SPDX-License-Identifier: BSD-3-Clause
// Reading fuzz inputs back for the regression replays (Core/Testing/TestFuzzRegressions.cxx,
// Testing/Cxx/TestFuzzVtpRegressions.cxx).
#ifndef TreeRemodelFuzzReplay_h
#define TreeRemodelFuzzReplay_h

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

namespace treeremodel
{
namespace fuzz
{

inline std::vector<std::uint8_t> ReadAll(const std::filesystem::path& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(
    std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The regular files of `dir` but its README (.md), sorted: the same order on every machine.
inline std::vector<std::filesystem::path> FilesIn(const std::filesystem::path& dir)
{
  std::vector<std::filesystem::path> files;
  if (std::filesystem::is_directory(dir))
  {
    for (const auto& entry : std::filesystem::directory_iterator(dir))
    {
      if (entry.is_regular_file() && entry.path().extension() != ".md")
      {
        files.push_back(entry.path());
      }
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

} // namespace fuzz
} // namespace treeremodel

#endif
