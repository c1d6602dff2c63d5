// SPDX-License-Identifier: BSD-3-Clause
// Replays hostile inputs through the fuzzers' bodies (Testing/Fuzz/FuzzTargets.h), so the
// main suite (and its ASan/UBSan build) keeps every input the fuzzers ever broke the cores
// with (Testing/Data/fuzz-regressions) and the committed fuzz corpus.
#include "FuzzReplay.h"
#include "FuzzTargets.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace
{
using treeremodel::fuzz::FilesIn;
using treeremodel::fuzz::ReadAll;

const fs::path Source = TREEREMODEL_SOURCE_DIR;

void ReplayDirectory(const fs::path& dir)
{
  const auto files = FilesIn(dir);
  ASSERT_FALSE(files.empty()) << dir;
  for (const auto& file : files)
  {
    SCOPED_TRACE(file.string());
    const auto bytes = ReadAll(file);
    treeremodel::fuzz::FuzzReader(bytes.data(), bytes.size());
    treeremodel::fuzz::FuzzChain(bytes.data(), bytes.size());
    treeremodel::fuzz::FuzzQSM(bytes.data(), bytes.size());
  }
}
} // namespace

TEST(FuzzRegressions, FoundInputs)
{
  ReplayDirectory(Source / "Testing/Data/fuzz-regressions");
}

TEST(FuzzRegressions, ReaderCorpus)
{
  ReplayDirectory(Source / "Testing/Fuzz/corpus/reader");
}

TEST(FuzzRegressions, ChainCorpus)
{
  ReplayDirectory(Source / "Testing/Fuzz/corpus/chain");
}

TEST(FuzzRegressions, QSMCorpus)
{
  ReplayDirectory(Source / "Testing/Fuzz/corpus/qsm");
}
