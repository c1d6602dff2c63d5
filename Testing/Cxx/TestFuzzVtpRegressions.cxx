// SPDX-License-Identifier: BSD-3-Clause
// Replays hostile inputs through the .vtp fuzzers' bodies (Testing/Fuzz/FuzzTreeVtp.h), so the
// main suite (and its ASan/UBSan build) keeps every input they ever broke the input check or a
// consumer with (Testing/Data/fuzz-regressions, every file through both bodies, as the cores'
// replay does) and their committed corpus.
#include "FuzzReplay.h"
#include "FuzzTreeVtp.h"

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

void Replay(const fs::path& dir, bool program, bool xml)
{
  const auto files = FilesIn(dir);
  ASSERT_FALSE(files.empty()) << dir;
  for (const auto& file : files)
  {
    SCOPED_TRACE(file.string());
    const auto bytes = ReadAll(file);
    if (program)
    {
      treeremodel::fuzz::FuzzTreeVtp(bytes.data(), bytes.size());
    }
    if (xml)
    {
      treeremodel::fuzz::FuzzTreeVtpXml(bytes.data(), bytes.size());
    }
  }
}
} // namespace

TEST(FuzzVtpRegressions, FoundInputs)
{
  Replay(Source / "Testing/Data/fuzz-regressions", true, true);
}

TEST(FuzzVtpRegressions, Corpus)
{
  Replay(Source / "Testing/Fuzz/corpus/vtp", true, false);
}

TEST(FuzzVtpRegressions, XmlCorpus)
{
  Replay(Source / "Testing/Fuzz/corpus/vtp-xml", false, true);
}

// The seeds' trees pass the check whole: the fuzzers start from valid input.
TEST(FuzzVtpRegressions, BaseTreesAreValid)
{
  for (const auto& tree : treeremodel::fuzz::BaseTrees())
  {
    std::string error;
    if (tree->GetNumberOfPolys() > 0)
    {
      EXPECT_TRUE(treeremodel::ValidateRemodelledTree(tree, treeremodel::AllTreeParts, error))
        << error;
    }
  }
}
