// SPDX-License-Identifier: BSD-3-Clause
// TreeQSM's .mat files: the generator's QSMs written as TreeQSM saves them and read back
// equal to the text export's table, TreeQSM 2.0's plain variables, other numeric classes
// and layouts, and every malformed file named in its error.
#include "QSMGenerator.h"
#include "QSMMatFile.h"
#include "QSMSkeleton.h"
#include "QSMTable.h"
#include "TreeGenerator.h"

#include <gtest/gtest.h>
#include <matio.h>

#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

using namespace treeremodel;

namespace
{
std::string TempPath(const std::string& name)
{
  return testing::TempDir() + "qsmmat-" + std::to_string(::getpid()) + "-" + name;
}

/// A file's bytes, to be damaged and written back (WriteBytes) by the hostile-header tests.
std::vector<char> ReadBytes(const std::string& path)
{
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

void WriteBytes(const std::string& path, const std::vector<char>& bytes)
{
  std::ofstream(path, std::ios::binary)
    .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// The generator's TreeQSM text export of a 3-level tree with gap-filling cylinders, parsed:
/// what a .mat of the same model must read as.
QSMTable ReferenceTable(std::uint32_t seed = 11)
{
  TreeGeneratorOptions tree;
  tree.Seed = seed;
  tree.Levels = 3;
  tree.ChildrenPerBranch = { 5, 3 };
  QSMGeneratorOptions options;
  options.Format = QSMWriteFormat::TreeQSMText;
  options.AddedCylinders = true;
  options.GapsAndOverlaps = true;
  const GeneratedQSM qsm = GenerateQSM(tree, options);
  const std::string text = QSMText(qsm, options);
  QSMTable table;
  std::string error;
  EXPECT_TRUE(ParseQSMBuffer(text.data(), text.size(), "reference.txt", {}, table, error)) << error;
  return table;
}

void ExpectSameCylinders(const QSMTable& expected, const QSMTable& actual, double tolerance)
{
  ASSERT_EQ(actual.Cylinders.size(), expected.Cylinders.size());
  EXPECT_EQ(actual.HasBranches, expected.HasBranches);
  EXPECT_EQ(actual.HasOrders, expected.HasOrders);
  for (std::size_t i = 0; i < expected.Cylinders.size(); ++i)
  {
    const QSMCylinder& e = expected.Cylinders[i];
    const QSMCylinder& a = actual.Cylinders[i];
    SCOPED_TRACE("cylinder row " + std::to_string(i + 1));
    EXPECT_EQ(a.Id, e.Id);
    EXPECT_EQ(a.Parent, e.Parent);
    EXPECT_EQ(a.Extension, e.Extension);
    EXPECT_EQ(a.Branch, e.Branch);
    EXPECT_EQ(a.BranchOrder, e.BranchOrder);
    EXPECT_EQ(a.Added, e.Added);
    EXPECT_EQ(a.Line, i + 1); // errors name the row
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(a.Start[k], e.Start[k], tolerance);
      EXPECT_NEAR(a.End[k], e.End[k], tolerance);
    }
    EXPECT_NEAR(a.Radius, e.Radius, tolerance);
  }
}

/// Writes the given variables (freed here) to a MAT 5 file.
bool WriteVariables(const std::string& path, const std::vector<matvar_t*>& variables)
{
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  bool ok = mat != nullptr;
  for (matvar_t* var : variables)
  {
    ok = ok && var && Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE) == 0;
    Mat_VarFree(var);
  }
  if (mat)
  {
    Mat_Close(mat);
  }
  return ok;
}

template<typename T>
matvar_t* Numeric(const char* name,
  matio_classes classType,
  matio_types dataType,
  std::vector<T> values,
  std::size_t rows,
  std::size_t columns)
{
  std::size_t dims[2] = { rows, columns };
  return Mat_VarCreate(name, classType, dataType, 2, dims, values.data(), 0);
}

matvar_t* Doubles(const char* name,
  std::vector<double> values,
  std::size_t rows,
  std::size_t columns)
{
  return Numeric<double>(name, MAT_C_DOUBLE, MAT_T_DOUBLE, std::move(values), rows, columns);
}

/// A struct QSM whose cylinder struct holds `fields` (owned by it afterwards).
matvar_t* QSMStruct(const std::vector<matvar_t*>& fields, std::size_t models = 1)
{
  std::vector<const char*> names;
  for (matvar_t* f : fields)
  {
    names.push_back(f->name);
  }
  names.push_back(nullptr);
  std::size_t one[2] = { 1, 1 };
  matvar_t* cylinder = Mat_VarCreateStruct2("cylinder", 2, one, names.data());
  for (matvar_t* f : fields)
  {
    Mat_VarSetStructFieldByName(cylinder, f->name, 0, f);
  }
  const char* qsmFields[] = { "cylinder", nullptr };
  std::size_t dims[2] = { 1, models };
  matvar_t* qsm = Mat_VarCreateStruct2("QSM", 2, dims, qsmFields);
  Mat_VarSetStructFieldByName(qsm, "cylinder", 0, cylinder);
  for (std::size_t m = 1; m < models; ++m)
  {
    Mat_VarSetStructFieldByName(qsm, "cylinder", m, Mat_VarDuplicate(cylinder, 1));
  }
  return qsm;
}

/// Three cylinders up the z axis and one to the side: radius, length, start, axis, parent
/// in double; the caller adds or replaces fields.
std::vector<matvar_t*> SmallCylinderFields()
{
  return { Doubles("radius", { 0.1, 0.08, 0.03 }, 3, 1),
    Doubles("length", { 2.0, 1.0, 1.0 }, 3, 1),
    Doubles("start", { 0, 0, 0, 0, 0, 0, 0, 2, 2 }, 3, 3),
    Doubles("axis", { 0, 0, 1, 0, 0, 0, 1, 1, 0 }, 3, 3),
    Doubles("parent", { 0, 1, 1 }, 3, 1) };
}

/// The error of reading `path` and building its skeleton (the reader's whole check).
std::string ReadError(const std::string& path)
{
  QSMTable table;
  std::string error;
  if (ReadQSMMatFile(path, table, error))
  {
    QSMSkeleton qsm;
    EXPECT_FALSE(BuildQSMSkeleton(table, {}, qsm, error)) << path << " was accepted";
  }
  return error;
}
} // namespace

TEST(QSMMatFile, TreeQSMStructReadsAsTheTextExport)
{
  const QSMTable reference = ReferenceTable();
  ASSERT_GT(reference.Cylinders.size(), 50u);
  ASSERT_TRUE(reference.HasBranches && reference.HasOrders);
  for (const bool hdf5 : { false, true })
  {
    SCOPED_TRACE(hdf5 ? "MAT 7.3" : "MAT 5, compressed");
    const std::string path = TempPath(hdf5 ? "v73.mat" : "v5.mat");
    std::string error;
    ASSERT_TRUE(WriteQSMMatFile(reference, path, hdf5, error)) << error;
    QSMTable table;
    ASSERT_TRUE(ReadQSMMatFile(path, table, error)) << error;
    EXPECT_EQ(table.Format, QSMFormat::TreeQSMMat);
    EXPECT_STREQ(QSMFormatName(table.Format), "TreeQSM .mat");
    // The axis is stored unit and the end recomputed: equal to rounding.
    ExpectSameCylinders(reference, table, 1e-9);
    std::size_t added = 0;
    for (const QSMCylinder& c : table.Cylinders)
    {
      added += c.Added ? 1 : 0;
    }
    EXPECT_GT(added, 0u); // the logical field came through
    QSMSkeleton fromText, fromMat;
    ASSERT_TRUE(BuildQSMSkeleton(reference, {}, fromText, error)) << error;
    ASSERT_TRUE(BuildQSMSkeleton(table, {}, fromMat, error)) << error;
    EXPECT_EQ(fromMat.Skeleton.Branches.size(), fromText.Skeleton.Branches.size());
    EXPECT_EQ(fromMat.BranchFileId, fromText.BranchFileId);
    EXPECT_EQ(fromMat.BranchFileOrder, fromText.BranchFileOrder);
    std::remove(path.c_str());
  }
}

TEST(QSMMatFile, TreeQSM20VariablesRead)
{
  // TreeQSM 2.0: Rad, Len, Sta, Axe, CPar, CExt and BoC (branch, order, position).
  const std::string path = TempPath("v20.mat");
  ASSERT_TRUE(WriteVariables(path,
    { Doubles("Rad", { 0.1, 0.08, 0.03 }, 3, 1),
      Doubles("Len", { 2.0, 1.0, 1.0 }, 3, 1),
      Doubles("Sta", { 0, 0, 0, 0, 0, 0, 0, 2, 2 }, 3, 3),
      Doubles("Axe", { 0, 0, 1, 0, 0, 0, 1, 1, 0 }, 3, 3),
      Numeric<std::uint32_t>("CPar", MAT_C_UINT32, MAT_T_UINT32, { 0, 1, 1 }, 3, 1),
      Numeric<std::uint32_t>("CExt", MAT_C_UINT32, MAT_T_UINT32, { 2, 0, 0 }, 3, 1),
      Doubles("BoC", { 1, 1, 2, 0, 0, 1, 1, 2, 1 }, 3, 3) }));
  QSMTable table;
  std::string error;
  ASSERT_TRUE(ReadQSMMatFile(path, table, error)) << error;
  ASSERT_EQ(table.Cylinders.size(), 3u);
  EXPECT_EQ(table.Cylinders[0].Parent, -1);
  EXPECT_EQ(table.Cylinders[2].Parent, 1);
  EXPECT_EQ(table.Cylinders[0].Extension, 2);
  EXPECT_EQ(table.Cylinders[1].Extension, -1);
  EXPECT_EQ(table.Cylinders[2].Branch, 2);
  EXPECT_EQ(table.Cylinders[2].BranchOrder, 1);
  // start (0, 0, 2), axis (1, 0, 0), length 1
  EXPECT_DOUBLE_EQ(table.Cylinders[2].End.x, 1.0);
  EXPECT_DOUBLE_EQ(table.Cylinders[2].End.z, 2.0);
  EXPECT_DOUBLE_EQ(table.Cylinders[1].End.z, 3.0);
  std::remove(path.c_str());
}

TEST(QSMMatFile, OtherClassesAndLayoutsRead)
{
  // single radii, a 1 x n length, 3 x n start and axis (one column per cylinder), uint16
  // parents, no branch ids (derived from the parents), and two models (the first is read,
  // with a warning)
  const std::string path = TempPath("classes.mat");
  ASSERT_TRUE(WriteVariables(path,
    { QSMStruct(
      { Numeric<float>("radius", MAT_C_SINGLE, MAT_T_SINGLE, { 0.1f, 0.08f, 0.03f, 0.02f }, 4, 1),
        Doubles("length", { 2.0, 1.0, 1.0, 0.5 }, 1, 4),
        Doubles("start", { 0, 0, 0, 0, 0, 2, 0, 0, 2, 1, 0, 2 }, 3, 4),
        Doubles("axis", { 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0, 0 }, 3, 4),
        Numeric<std::uint16_t>("parent", MAT_C_UINT16, MAT_T_UINT16, { 0, 1, 1, 3 }, 4, 1) },
      2) }));
  QSMTable table;
  std::string error;
  ASSERT_TRUE(ReadQSMMatFile(path, table, error)) << error;
  ASSERT_EQ(table.Cylinders.size(), 4u);
  EXPECT_FALSE(table.HasBranches);
  EXPECT_NEAR(table.Cylinders[0].Radius, 0.1, 1e-7);
  EXPECT_DOUBLE_EQ(table.Cylinders[1].Start.z, 2.0);
  EXPECT_DOUBLE_EQ(table.Cylinders[1].End.z, 3.0);
  EXPECT_DOUBLE_EQ(table.Cylinders[2].End.x, 1.0);
  EXPECT_DOUBLE_EQ(table.Cylinders[3].Start.x, 1.0);
  EXPECT_DOUBLE_EQ(table.Cylinders[3].End.x, 1.5);
  EXPECT_EQ(table.Cylinders[3].Parent, 3);
  ASSERT_FALSE(table.Warnings.empty());
  EXPECT_NE(table.Warnings[0].find("2 models"), std::string::npos) << table.Warnings[0];
  QSMSkeleton qsm;
  ASSERT_TRUE(BuildQSMSkeleton(table, {}, qsm, error)) << error;
  EXPECT_EQ(qsm.Skeleton.Branches.size(), 2u); // the stem and one side branch
  std::remove(path.c_str());
}

TEST(QSMMatFile, BadFilesAreNamed)
{
  const std::string dir = testing::TempDir();
  // not a .mat at all
  const std::string text = TempPath("text.mat");
  std::ofstream(text) << "0.1\t2\t0\t0\t0\t0\t0\t1\t0\t0\n";
  std::string error = ReadError(text);
  EXPECT_NE(error.find(text + ": not a valid MATLAB .mat file"), std::string::npos) << error;
  // missing, and a directory
  error = ReadError(TempPath("missing.mat"));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
  error = ReadError(dir);
  EXPECT_NE(error.find("not a regular file"), std::string::npos) << error;

  struct Case
  {
    const char* Name;
    std::vector<matvar_t*> Variables;
    const char* Expected;
  };
  auto withField = [](const char* drop, matvar_t* add)
  {
    std::vector<matvar_t*> fields;
    for (matvar_t* f : SmallCylinderFields())
    {
      if (drop && std::string(f->name) == drop)
      {
        Mat_VarFree(f);
        continue;
      }
      fields.push_back(f);
    }
    if (add)
    {
      fields.push_back(add);
    }
    return std::vector<matvar_t*>{ QSMStruct(fields) };
  };
  std::size_t one[2] = { 1, 5 };
  const Case cases[] = {
    { "none.mat", { Doubles("x", { 1.0 }, 1, 1) }, "no TreeQSM model" },
    { "noparent.mat", withField("parent", nullptr), "QSM(1).cylinder.parent is missing" },
    { "shortlength.mat",
      withField("length", Doubles("length", { 1.0, 2.0 }, 2, 1)),
      "QSM(1).cylinder.length holds 2 values where 3 cylinders need one each" },
    { "charradius.mat",
      withField(
        "radius", Mat_VarCreate("radius", MAT_C_CHAR, MAT_T_UTF8, 2, one, (void*)"abcde", 0)),
      "QSM(1).cylinder.radius" },
    { "flatstart.mat",
      withField("start", Doubles("start", { 0, 0, 0, 0, 0, 0 }, 2, 3)),
      "QSM(1).cylinder.start must be 3 x 3" },
    { "branchonly.mat",
      withField(nullptr, Doubles("branch", { 1, 1, 2 }, 3, 1)),
      "BranchOrder is missing beside branch" },
    { "farparent.mat",
      withField("parent", Doubles("parent", { 0, 1, 99 }, 3, 1)),
      ":3: " }, // the row names the cylinder, as a line of the text export would
    { "nanstart.mat",
      withField("start", Doubles("start", { 0, 0, 0, 0, 0, 0, 0, NAN, 2 }, 3, 3)),
      ":2: cylinder 2: start" }, // n x 3, column-major: element 7 is cylinder 2's z
  };
  for (const Case& c : cases)
  {
    SCOPED_TRACE(c.Name);
    const std::string path = TempPath(c.Name);
    ASSERT_TRUE(WriteVariables(path, c.Variables));
    error = ReadError(path);
    std::cout << error << "\n";
    EXPECT_EQ(error.rfind(path, 0), 0u) << error; // starts with the file's name
    EXPECT_NE(error.find(c.Expected), std::string::npos) << error;
    std::remove(path.c_str());
  }
  std::remove(text.c_str());
}

TEST(QSMMatFile, HostileHeadersAreRefusedBeforeLibmatioReadsThem)
{
  // libmatio sizes its buffers from the headers: a valid file whose QSM struct then claims
  // 2^31 - 1 elements would cost it gigabytes; the structure check refuses it first.
  const std::string path = TempPath("hostile.mat");
  ASSERT_TRUE(WriteVariables(path, { QSMStruct(SmallCylinderFields()) }));
  std::vector<char> bytes = ReadBytes(path);
  // header 128, the variable's tag 8, array flags 16, dimensions' tag 8: the dimensions
  ASSERT_GT(bytes.size(), 168u);
  std::int32_t dims[2];
  std::memcpy(dims, bytes.data() + 160, sizeof(dims));
  ASSERT_EQ(dims[0], 1);
  ASSERT_EQ(dims[1], 1);
  dims[1] = 0x7fffffff;
  std::memcpy(bytes.data() + 160, dims, sizeof(dims));
  WriteBytes(path, bytes);
  std::string error = ReadError(path);
  EXPECT_NE(error.find("not a valid MATLAB .mat file: a struct or cell claims 2147483647 members"),
    std::string::npos)
    << error;
  // cut short: an element runs past the end
  bytes.resize(bytes.size() - 40);
  WriteBytes(path, bytes);
  error = ReadError(path);
  EXPECT_NE(error.find("not a valid MATLAB .mat file"), std::string::npos) << error;
  std::remove(path.c_str());
}

TEST(QSMMatFile, ArrayFlagsOfAnotherLengthAreRefused)
{
  // libmatio takes the 8 bytes after the array flags' two words as the dimensions' tag and
  // reads the dimensions from there, whatever length the flags' tag gives; the check walked
  // by that length. fuzz_mat's file (corpus/mat/regression-flags-length.mat) had flags of 86
  // bytes, so libmatio read the field name "Branch" as 1851880002 x 26723 elements and asked
  // calloc for 396 TB; the structure check now refuses any flags but two words.
  const std::string path = TempPath("flags-length.mat");
  ASSERT_TRUE(WriteVariables(path, { QSMStruct(SmallCylinderFields()) }));
  std::vector<char> bytes = ReadBytes(path);
  // header 128, the variable's tag 8: the array flags' tag (type 6, length 8)
  ASSERT_GT(bytes.size(), 160u);
  std::uint32_t flagsTag[2];
  std::memcpy(flagsTag, bytes.data() + 136, sizeof(flagsTag));
  ASSERT_EQ(flagsTag[0], 6u);
  ASSERT_EQ(flagsTag[1], 8u);
  QSMTable table;
  std::string error;
  ASSERT_TRUE(ReadQSMMatFile(path, table, error)) << "the control reads: " << error;
  for (const std::uint32_t length : { 16u, 86u, 4u })
  {
    flagsTag[1] = length;
    std::memcpy(bytes.data() + 136, flagsTag, sizeof(flagsTag));
    WriteBytes(path, bytes);
    error = ReadError(path);
    EXPECT_NE(
      error.find("not a valid MATLAB .mat file: a variable's header is damaged"), std::string::npos)
      << "flags of " << length << " bytes: " << error;
  }
  std::remove(path.c_str());
}

TEST(QSMMatFile, FuzzCorpusReadsWithoutHarm)
{
  // Testing/Fuzz/corpus/mat: the seeds and what fuzz_mat found (libmatio faulting on a struct
  // without field names, reserving gigabytes and freeing 10^9 members for a 716-byte file);
  // each now reads or fails with a message naming the file.
  const std::string dir = std::string(TREEREMODEL_SOURCE_DIR) + "/Testing/Fuzz/corpus/mat";
  std::size_t files = 0, regressions = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
  {
    const std::string path = entry.path().string();
    QSMTable table;
    std::string error;
    const bool read = ReadQSMMatFile(path, table, error);
    if (!read)
    {
      EXPECT_EQ(error.rfind(path, 0), 0u) << error;
    }
    const bool regression = entry.path().filename().string().rfind("regression-", 0) == 0;
    EXPECT_TRUE(read || regression) << path << ": " << error; // the seeds read
    ++files;
    regressions += regression ? 1 : 0;
  }
  EXPECT_GE(files, 7u);
  EXPECT_GE(regressions, 5u);
}

TEST(QSMMatFile, NameTest)
{
  EXPECT_TRUE(IsQSMMatFileName("tree.mat"));
  EXPECT_TRUE(IsQSMMatFileName("/a/b/Tree.MAT"));
  EXPECT_FALSE(IsQSMMatFileName("tree.txt"));
  EXPECT_FALSE(IsQSMMatFileName("mat"));
}
