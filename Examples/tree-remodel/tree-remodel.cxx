// SPDX-License-Identifier: BSD-3-Clause
// tree-remodel: command-line front end of the TreeRemodel filters.
//
//   tree-remodel info FILE [--levels A,B,C] [--json]
//   tree-remodel remodel FILE [--levels A,B,C] [--no-simplify] [--drop-orphans]
//                        [--file-widths] [--skeleton S.vtp] [--mesh M.vtp]
//   tree-remodel generate OUT.obj [--branches N] [--levels L] [--seed S]
//                        [--layout quads|triangles|tube|arbaro] [--names xfrog|lower|upper]
//                        [--leaves] [--z-up] [--whorls] [--truth TRUTH.json]
//   tree-remodel render FILE [--distance D] [--size WxH] [--frames N] [--image OUT.png]
//                        [--time T] [--wind S] [--static] [--json]
//   tree-remodel animate FILE --frames N --out DIR [--fps F] [--wind S] [--distance D]
//                        [--size WxH]
//
// Errors go to stderr and the exit status is non-zero. Outputs are written to a
// temporary file next to the target and renamed, so a failure never leaves a
// half-written file.

#include "vtkAlgorithm.h"
#include "vtkBranchWrapper.h"
#include "vtkCommand.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkSkeletonExtractor.h"
#include "vtkSkinDeformer.h"
#include "vtkStringArray.h"
#include "vtkTreeRemodeler.h"
#include "vtkTreeTessellationMapper.h"
#include "vtkWindAnimator.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"
#include "vtkXfrogReader.h"

#include "QSMGenerator.h"
#include "TreeDataValidation.h"
#include "TreeFileReader.h"
#include "TreeGenerator.h"
#include "TreeOutputFiles.h"
#include "TreeRenderTiming.h"
#include "TreeWindowImage.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace
{
constexpr const char* Usage =
  "usage:\n"
  "  tree-remodel info FILE [--levels A,B,C] [--json]\n"
  "  tree-remodel remodel FILE [--levels A,B,C] [--no-simplify] [--drop-orphans]\n"
  "                       [--file-widths | --expression1-widths] [--skeleton S.vtp]\n"
  "                       [--mesh M.vtp]\n"
  "  tree-remodel generate OUT.obj [--branches N] [--levels L] [--seed S]\n"
  "                       [--layout quads|triangles|tube|arbaro] [--names xfrog|lower|upper]\n"
  "                       [--leaves] [--z-up] [--whorls] [--truth TRUTH.json]\n"
  "                       [--ring N] [--tip open|apex|polygon|fan] [--cap-base]\n"
  "                       [--grouping branch|none|object]   (with --layout tube)\n"
  "                       [--qsm simpleforest|archi|treeqsm [--oddities] [--shuffle]\n"
  "                        [--offset X,Y,Z] [--scale S]]   (a QSM cylinder table instead)\n"
  "  tree-remodel render FILE [--distance D] [--size WxH] [--frames N] [--image OUT.png]\n"
  "                       [--time T] [--wind S] [--static] [--json]\n"
  "  tree-remodel animate FILE --frames N --out DIR [--fps F] [--wind S] [--distance D]\n"
  "                       [--size WxH]\n"
  "      FILE: an Xfrog .obj or a QSM cylinder table (.csv: SimpleForest, rTwig, aRchi;\n"
  "      .txt: TreeQSM), remodelled on the fly, or a remodelled .vtp (remodel --mesh).\n"
  "      Draws offscreen with vtkTreeTessellationMapper, the camera D world units from the\n"
  "      centre of the tree's bounds (default 1.5 x their diagonal); --static draws the\n"
  "      .obj's own branch faces with vtkPolyDataMapper instead (the baseline).\n"
  "      --time T poses the tree in the wind (vtkWindAnimator) at T seconds, with wind\n"
  "      strength S (default 1); with --static the remodelled base mesh is posed on the\n"
  "      CPU (vtkSkinDeformer). animate writes DIR/frame_0000.png ... at times i / F\n"
  "      (default F = 24 frames per second).\n";

/// Collects VTK errors so they reach stderr once, cleanly, without VTK's banner.
class ErrorCollector : public vtkCommand
{
public:
  static ErrorCollector* New() { return new ErrorCollector; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    if (!data)
    {
      return;
    }
    const std::string message = static_cast<const char*>(data);
    // The executive's own "returned failure for request" dump repeats the
    // algorithm's error in pipeline jargon: the algorithm's message suffices.
    if (message.find("returned failure for request") != std::string::npos)
    {
      return;
    }
    (event == vtkCommand::ErrorEvent ? this->Errors : this->Warnings).push_back(Strip(message));
  }
  void Watch(vtkAlgorithm* algorithm)
  {
    algorithm->AddObserver(vtkCommand::ErrorEvent, this);
    algorithm->AddObserver(vtkCommand::WarningEvent, this);
    algorithm->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, this);
  }
  std::vector<std::string> Errors, Warnings;

private:
  /// VTK messages read "ERROR: In file, line N\nclass (0x...): text": keep the text.
  static std::string Strip(const std::string& message)
  {
    std::string text = message;
    const auto banner = text.find("): ");
    if (banner != std::string::npos)
    {
      text = text.substr(banner + 3);
    }
    while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
    {
      text.pop_back();
    }
    return text;
  }
};

struct Arguments
{
  std::vector<std::string> Positional;
  std::map<std::string, std::string> Options; // "--key" -> value ("" for flags)
};

bool ParseArguments(int argc,
  char* argv[],
  const std::vector<std::string>& withValue,
  const std::vector<std::string>& flags,
  Arguments& args,
  std::string& error)
{
  for (int i = 2; i < argc; ++i)
  {
    const std::string arg = argv[i];
    if (arg.rfind("--", 0) != 0)
    {
      args.Positional.push_back(arg);
      continue;
    }
    if (std::find(withValue.begin(), withValue.end(), arg) != withValue.end())
    {
      if (i + 1 >= argc)
      {
        error = "option " + arg + " needs a value";
        return false;
      }
      args.Options[arg] = argv[++i];
    }
    else if (std::find(flags.begin(), flags.end(), arg) != flags.end())
    {
      args.Options[arg] = "";
    }
    else
    {
      error = "unknown option " + arg;
      return false;
    }
  }
  return true;
}

int Fail(const std::string& message)
{
  std::cerr << "tree-remodel: error: " << message << "\n";
  return 1;
}

/// Every collected error, each starting with `file` (a user running a batch over many files
/// must see which one failed); `fallback` when none was collected.
int FailAll(const ErrorCollector& errors, const std::string& fallback, const std::string& file)
{
  if (errors.Errors.empty())
  {
    return Fail(fallback);
  }
  for (const auto& e : errors.Errors)
  {
    const bool named = !file.empty() && e.find(file) != std::string::npos;
    std::cerr << "tree-remodel: error: " << (named || file.empty() ? "" : file + ": ") << e;
    if (e.empty() || e.back() != '\n')
    {
      std::cerr << "\n";
    }
  }
  return 1;
}

/// Writes `data` as VTK XML to `file` (a temporary of a treefiles::OutputSet).
bool WritePolyData(vtkPolyData* data, const std::string& file)
{
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(data);
  writer->SetDataModeToAppended();
  writer->SetCompressorTypeToZLib();
  return writer->Write() == 1 && writer->GetErrorCode() == 0;
}

/// Writes `text` to `file` (a temporary of a treefiles::OutputSet).
bool WriteText(const std::string& file, const std::string& text)
{
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  return static_cast<bool>(out);
}

/// `info` of a QSM table: cylinders, branches per order, length and volume.
int InfoQSM(Arguments& args)
{
  vtkNew<ErrorCollector> errors;
  vtkNew<vtkQSMReader> reader;
  errors->Watch(reader);
  reader->SetFileName(args.Positional[0].c_str());
  reader->Update();
  if (!errors->Errors.empty() || reader->GetOutput()->GetNumberOfCells() == 0)
  {
    return FailAll(*errors, "no cylinders read from " + args.Positional[0], args.Positional[0]);
  }
  if (args.Options.count("--json"))
  {
    nlohmann::json out;
    out["file"] = args.Positional[0];
    out["format"] = reader->GetFormatName();
    out["cylinders"] = reader->GetNumberOfCylinders();
    out["addedCylinders"] = reader->GetNumberOfAddedCylinders();
    out["branches"] = reader->GetNumberOfBranches();
    out["bones"] = reader->GetNumberOfBones();
    out["totalLength"] = reader->GetTotalLength();
    out["cylinderVolume"] = reader->GetCylinderVolume();
    out["readSeconds"] = reader->GetReadTime();
    out["origin"] = { reader->GetOrigin()[0], reader->GetOrigin()[1], reader->GetOrigin()[2] };
    out["orders"] = nlohmann::json::array();
    for (int o = 0; o < reader->GetNumberOfOrders(); ++o)
    {
      out["orders"].push_back(
        { { "order", o }, { "branches", reader->GetNumberOfBranchesInOrder(o) } });
    }
    out["warnings"] = errors->Warnings;
    std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    return 0;
  }
  std::cout << "file:            " << args.Positional[0] << "\n"
            << "format:          " << reader->GetFormatName() << "\n"
            << "cylinders:       " << reader->GetNumberOfCylinders() << " ("
            << reader->GetNumberOfAddedCylinders() << " added)\n"
            << "branches:        " << reader->GetNumberOfBranches() << "\n"
            << "bones:           " << reader->GetNumberOfBones()
            << " (collinear cylinders merged)\n"
            << "total length:    " << reader->GetTotalLength() << "\n"
            << "cylinder volume: " << reader->GetCylinderVolume() << " (sum of pi r^2 l)\n"
            << "read time:       " << reader->GetReadTime() << " s\n"
            << "branches per order (0 = stem):\n";
  for (int o = 0; o < reader->GetNumberOfOrders(); ++o)
  {
    std::cout << "  " << o << ": " << reader->GetNumberOfBranchesInOrder(o) << "\n";
  }
  for (const auto& w : errors->Warnings)
  {
    std::cerr << "tree-remodel: warning: " << w << "\n";
  }
  return 0;
}

int Info(int argc, char* argv[])
{
  Arguments args;
  std::string error;
  if (!ParseArguments(argc, argv, { "--levels" }, { "--json" }, args, error) ||
    args.Positional.size() != 1)
  {
    return Fail(error.empty() ? std::string("info needs exactly one FILE\n") + Usage : error);
  }
  if (!treefiles::CheckInputFile(args.Positional[0], error))
  {
    return Fail(error);
  }
  if (IsQSMFile(args.Positional[0]))
  {
    return InfoQSM(args);
  }
  vtkNew<ErrorCollector> errors;
  vtkNew<vtkXfrogReader> reader;
  errors->Watch(reader);
  reader->SetFileName(args.Positional[0].c_str());
  if (args.Options.count("--levels"))
  {
    reader->SetLevelNames(args.Options["--levels"].c_str());
  }
  reader->Update();
  vtkPolyData* branches = reader->GetOutput(0);
  if (!errors->Errors.empty() || branches->GetNumberOfCells() == 0)
  {
    return FailAll(
      *errors, "no branch geometry read from " + args.Positional[0], args.Positional[0]);
  }

  // Per level: branches and cross-sections.
  const int numLevels = reader->GetNumberOfLevels();
  std::vector<long> levelBranches(numLevels, 0), levelSections(numLevels, 0);
  auto* branchLevel = vtkIntArray::SafeDownCast(branches->GetFieldData()->GetArray("BranchLevel"));
  auto* sectionOffset =
    vtkIntArray::SafeDownCast(branches->GetFieldData()->GetArray("BranchSectionOffset"));
  for (vtkIdType b = 0; b < reader->GetNumberOfBranches(); ++b)
  {
    const int level = branchLevel->GetValue(b);
    levelBranches[level]++;
    levelSections[level] += sectionOffset->GetValue(b + 1) - sectionOffset->GetValue(b);
  }

  if (args.Options.count("--json"))
  {
    nlohmann::json out;
    out["file"] = args.Positional[0];
    out["branches"] = reader->GetNumberOfBranches();
    out["crossSections"] = reader->GetNumberOfCrossSections();
    out["leaves"] = reader->GetNumberOfLeaves();
    out["levelsInferred"] = reader->GetLevelsWereInferred();
    out["readSeconds"] = reader->GetReadTime();
    out["levels"] = nlohmann::json::array();
    for (int l = 0; l < numLevels; ++l)
    {
      out["levels"].push_back({ { "name", reader->GetLevelName(l) },
        { "branches", levelBranches[l] },
        { "crossSections", levelSections[l] } });
    }
    out["warnings"] = errors->Warnings;
    std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    return 0;
  }
  std::cout << "file:           " << args.Positional[0] << "\n"
            << "branches:       " << reader->GetNumberOfBranches() << "\n"
            << "cross-sections: " << reader->GetNumberOfCrossSections() << "\n"
            << "leaves:         " << reader->GetNumberOfLeaves() << "\n"
            << "read time:      " << reader->GetReadTime() << " s\n"
            << "levels (" << (reader->GetLevelsWereInferred() ? "inferred" : "given")
            << ", root first):\n";
  for (int l = 0; l < numLevels; ++l)
  {
    std::cout << "  " << l << " " << reader->GetLevelName(l) << ": " << levelBranches[l]
              << " branches, " << levelSections[l] << " cross-sections\n";
  }
  for (const auto& w : errors->Warnings)
  {
    std::cerr << "tree-remodel: warning: " << w << (w.empty() || w.back() != '\n' ? "\n" : "");
  }
  return 0;
}

int Remodel(int argc, char* argv[])
{
  Arguments args;
  std::string error;
  if (!ParseArguments(argc,
        argv,
        { "--levels", "--skeleton", "--mesh" },
        { "--no-simplify", "--drop-orphans", "--file-widths", "--expression1-widths" },
        args,
        error) ||
    args.Positional.size() != 1)
  {
    return Fail(error.empty() ? std::string("remodel needs exactly one FILE\n") + Usage : error);
  }
  if (!args.Options.count("--skeleton") && !args.Options.count("--mesh"))
  {
    return Fail("remodel needs an output: --skeleton S.vtp and/or --mesh M.vtp");
  }
  // Outputs are checked before anything runs and written together at the end.
  treefiles::OutputSet outputs;
  if (!treefiles::CheckInputFile(args.Positional[0], error))
  {
    return Fail(error);
  }
  for (const char* option : { "--skeleton", "--mesh" })
  {
    if (args.Options.count(option) && !outputs.Add(args.Options[option], args.Positional, error))
    {
      return Fail(error);
    }
  }
  vtkNew<ErrorCollector> errors;
  const bool isQSM = IsQSMFile(args.Positional[0]);
  vtkSmartPointer<vtkAlgorithm> reader = NewTreeFileReader(args.Positional[0]);
  errors->Watch(reader);
  if (auto* xfrog = vtkXfrogReader::SafeDownCast(reader); xfrog && args.Options.count("--levels"))
  {
    xfrog->SetLevelNames(args.Options["--levels"].c_str());
  }
  // --skeleton alone runs the first stage only, so a tree that cannot be wrapped still
  // gives its skeleton; with --mesh the skeleton is the remodeler's second output.
  const bool wantMesh = args.Options.count("--mesh") > 0;
  const bool simplify = !args.Options.count("--no-simplify");
  const int orphans = args.Options.count("--drop-orphans")
    ? vtkSkeletonExtractor::DROP_ORPHANS
    : vtkSkeletonExtractor::ATTACH_TO_NEAREST_LOWER_LEVEL;
  if (auto* qsm = vtkQSMReader::SafeDownCast(reader))
  {
    qsm->SetSimplify(simplify); // a QSM's skeleton is the reader's, simplified there
  }
  vtkNew<vtkTreeRemodeler> remodeler;
  vtkNew<vtkSkeletonExtractor> extractor;
  vtkAlgorithm* last = remodeler;
  if (wantMesh)
  {
    remodeler->SetInputConnection(reader->GetOutputPort(0));
    remodeler->SetSimplify(simplify);
    remodeler->SetOrphanPolicy(orphans);
    if (args.Options.count("--file-widths"))
    {
      remodeler->SetWidthModel(vtkBranchWrapper::FILE_WIDTHS);
    }
    if (args.Options.count("--expression1-widths"))
    {
      remodeler->SetWidthModel(vtkBranchWrapper::EXPRESSION_1);
    }
  }
  else if (isQSM)
  {
    last = reader; // the reader's output is the skeleton
  }
  else
  {
    extractor->SetInputConnection(reader->GetOutputPort(0));
    extractor->SetSimplify(simplify);
    extractor->SetOrphanPolicy(orphans);
    last = extractor;
  }
  errors->Watch(last);

  // Run everything asked for before writing anything, so a failure writes nothing.
  last->Update();
  vtkPolyData* skeleton = wantMesh ? remodeler->GetSkeletonOutput()
    : isQSM                        ? vtkPolyData::SafeDownCast(reader->GetOutputDataObject(0))
                                   : extractor->GetOutput();
  vtkPolyData* mesh = remodeler->GetOutput();
  if (!errors->Errors.empty() || skeleton->GetNumberOfCells() == 0 ||
    (wantMesh && mesh->GetNumberOfCells() == 0))
  {
    return FailAll(
      *errors, "no skeleton or mesh could be built from " + args.Positional[0], args.Positional[0]);
  }
  for (const auto& w : errors->Warnings)
  {
    std::cerr << "tree-remodel: warning: " << w << (w.empty() || w.back() != '\n' ? "\n" : "");
  }
  if (wantMesh)
  {
    for (const auto& note : remodeler->GetWrapperWarnings())
    {
      std::cerr << "tree-remodel: note: " << note << "\n";
    }
  }
  const std::pair<const char*, vtkPolyData*> written[] = { { "--skeleton", skeleton },
    { "--mesh", mesh } };
  for (const auto& [option, data] : written)
  {
    if (args.Options.count(option))
    {
      const std::string& path = args.Options[option];
      const std::string temporary = outputs.Temporary(path);
      if (temporary.empty() || !WritePolyData(data, temporary))
      {
        return Fail("cannot write " + path);
      }
    }
  }
  if (!outputs.Commit(error))
  {
    return Fail(error);
  }
  if (args.Options.count("--skeleton"))
  {
    std::cout << "skeleton: " << skeleton->GetNumberOfCells() << " bones, "
              << skeleton->GetFieldData()->GetAbstractArray("BranchName")->GetNumberOfValues()
              << " branches -> " << args.Options["--skeleton"] << "\n";
  }
  if (wantMesh)
  {
    std::cout << "mesh: " << mesh->GetNumberOfCells() << " triangles, " << mesh->GetNumberOfPoints()
              << " vertices, " << remodeler->GetTrianglesPerBone() << " triangles per bone -> "
              << args.Options["--mesh"] << "\n";
  }
  return 0;
}

bool ParseNumber(const std::string& text, double& value);

/// Writes each (path, text) through a treefiles::OutputSet: all of them or none.
bool WriteTextFiles(const std::vector<std::pair<std::string, std::string>>& files,
  std::string& error)
{
  treefiles::OutputSet outputs;
  for (const auto& file : files)
  {
    if (!outputs.Add(file.first, {}, error))
    {
      return false;
    }
  }
  for (const auto& file : files)
  {
    const std::string temporary = outputs.Temporary(file.first);
    if (temporary.empty() || !WriteText(temporary, file.second))
    {
      error = "cannot write " + file.first;
      return false;
    }
  }
  return outputs.Commit(error);
}

/// `generate OUT --qsm FORMAT`: the tree as a QSM cylinder table (Core/QSMGenerator.h).
int GenerateQSM(Arguments& args, const treeremodel::TreeGeneratorOptions& tree)
{
  const std::map<std::string, treeremodel::QSMWriteFormat> formats{
    { "simpleforest", treeremodel::QSMWriteFormat::SimpleForest },
    { "archi", treeremodel::QSMWriteFormat::ARchi },
    { "treeqsm", treeremodel::QSMWriteFormat::TreeQSMText }
  };
  const std::string format = args.Options["--qsm"];
  if (!formats.count(format))
  {
    return Fail("unknown --qsm " + format + " (simpleforest, archi or treeqsm)");
  }
  treeremodel::QSMGeneratorOptions options;
  options.Format = formats.at(format);
  if (args.Options.count("--oddities"))
  {
    options.GapsAndOverlaps = options.WiderChildren = options.OffsetChildren = true;
    options.AddedCylinders = options.StemBaseBelowScan = true;
  }
  options.ShuffleRows = args.Options.count("--shuffle") > 0;
  if (args.Options.count("--offset") &&
    std::sscanf(args.Options["--offset"].c_str(),
      "%lf,%lf,%lf",
      &options.Offset.x,
      &options.Offset.y,
      &options.Offset.z) != 3)
  {
    return Fail("--offset needs X,Y,Z, got '" + args.Options["--offset"] + "'");
  }
  if (args.Options.count("--scale") &&
    (!ParseNumber(args.Options["--scale"], options.Scale) || !(options.Scale > 0.0)))
  {
    return Fail("--scale needs a positive number, got '" + args.Options["--scale"] + "'");
  }
  const treeremodel::GeneratedQSM qsm = treeremodel::GenerateQSM(tree, options);
  const std::string out = args.Positional[0];
  std::vector<std::pair<std::string, std::string>> files{ { out,
    treeremodel::QSMText(qsm, options) } };
  if (args.Options.count("--truth"))
  {
    files.push_back({ args.Options["--truth"], treeremodel::QSMTruthJson(qsm) + "\n" });
  }
  std::string error;
  if (!WriteTextFiles(files, error))
  {
    return Fail(error);
  }
  std::cout << "generated " << qsm.Cylinders.size() << " cylinders, " << qsm.Tree.Branches.size()
            << " branches (" << format << ") -> " << out << "\n";
  return 0;
}

int Generate(int argc, char* argv[])
{
  Arguments args;
  std::string error;
  if (!ParseArguments(argc,
        argv,
        { "--branches",
          "--levels",
          "--seed",
          "--layout",
          "--names",
          "--truth",
          "--qsm",
          "--offset",
          "--scale",
          "--ring",
          "--tip",
          "--grouping" },
        { "--leaves", "--z-up", "--whorls", "--oddities", "--shuffle", "--cap-base" },
        args,
        error) ||
    args.Positional.size() != 1)
  {
    return Fail(
      error.empty() ? std::string("generate needs exactly one OUT.obj\n") + Usage : error);
  }
  treeremodel::TreeGeneratorOptions options;
  // Whole numbers, each read whole: "12abc", "1e3" and "-1" are refused, not read in part.
  auto wholeNumber = [&args](const char* option, long long low, long long high, long long& value)
  {
    const std::string& text = args.Options[option];
    const bool digits = !text.empty() && text.size() <= 18 &&
      std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
    value = digits ? std::stoll(text) : -1;
    return digits && value >= low && value <= high;
  };
  long long levels = 3, branches = 0, seed = 0;
  if (args.Options.count("--levels") && !wholeNumber("--levels", 1, 5, levels))
  {
    return Fail(
      "--levels must be a whole number from 1 to 5, got '" + args.Options["--levels"] + "'");
  }
  if (args.Options.count("--branches"))
  {
    if (!wholeNumber("--branches", 1, 10000000, branches))
    {
      return Fail("--branches must be a whole number from 1 to 10000000, got '" +
        args.Options["--branches"] + "'");
    }
    options = treeremodel::OptionsForBranchCount(
      static_cast<std::size_t>(branches), static_cast<int>(levels));
  }
  options.Levels = static_cast<int>(levels);
  if (args.Options.count("--seed"))
  {
    if (!wholeNumber("--seed", 0, 4294967295LL, seed))
    {
      return Fail(
        "--seed must be a whole number from 0 to 4294967295, got '" + args.Options["--seed"] + "'");
    }
    options.Seed = static_cast<std::uint32_t>(seed);
  }
  const std::string layout = args.Options.count("--layout") ? args.Options["--layout"] : "quads";
  const std::map<std::string, treeremodel::SectionLayout> layouts{
    { "quads", treeremodel::SectionLayout::Quads },
    { "triangles", treeremodel::SectionLayout::TrianglePairs },
    { "tube", treeremodel::SectionLayout::Tube },
    { "arbaro", treeremodel::SectionLayout::Arbaro }
  };
  if (!layouts.count(layout))
  {
    return Fail("unknown --layout " + layout);
  }
  options.Layout = layouts.at(layout);
  const std::string names = args.Options.count("--names") ? args.Options["--names"] : "xfrog";
  const std::map<std::string, treeremodel::NameStyle> styles{
    { "xfrog", treeremodel::NameStyle::Capitalized },
    { "lower", treeremodel::NameStyle::Lowercase },
    { "upper", treeremodel::NameStyle::Uppercase }
  };
  if (!styles.count(names))
  {
    return Fail("unknown --names " + names);
  }
  options.Names = styles.at(names);
  // Other generators' tube forms (issue 12): ring size, tip and base, grouping.
  long long ring = 4;
  if (args.Options.count("--ring") && !wholeNumber("--ring", 3, 64, ring))
  {
    return Fail("--ring must be a whole number from 3 to 64, got '" + args.Options["--ring"] + "'");
  }
  options.RingVertices = static_cast<int>(ring);
  const std::map<std::string, treeremodel::TubeEnd> tips{ { "open", treeremodel::TubeEnd::Open },
    { "apex", treeremodel::TubeEnd::Apex },
    { "polygon", treeremodel::TubeEnd::Polygon },
    { "fan", treeremodel::TubeEnd::CentreFan } };
  const std::string tip = args.Options.count("--tip") ? args.Options["--tip"] : "open";
  if (!tips.count(tip))
  {
    return Fail("unknown --tip " + tip + " (open, apex, polygon or fan)");
  }
  options.TipEnd = tips.at(tip);
  options.CapBase = args.Options.count("--cap-base") > 0;
  const std::map<std::string, treeremodel::BranchGrouping> groupings{
    { "branch", treeremodel::BranchGrouping::PerBranch },
    { "none", treeremodel::BranchGrouping::None },
    { "object", treeremodel::BranchGrouping::OneObject }
  };
  const std::string grouping =
    args.Options.count("--grouping") ? args.Options["--grouping"] : "branch";
  if (!groupings.count(grouping))
  {
    return Fail("unknown --grouping " + grouping + " (branch, none or object)");
  }
  options.Grouping = groupings.at(grouping);
  if ((options.RingVertices != 4 || options.TipEnd != treeremodel::TubeEnd::Open ||
        options.CapBase || options.Grouping != treeremodel::BranchGrouping::PerBranch) &&
    options.Layout != treeremodel::SectionLayout::Tube)
  {
    return Fail("--ring, --tip, --cap-base and --grouping need --layout tube");
  }
  options.Leaves = args.Options.count("--leaves") > 0;
  options.ZUp = args.Options.count("--z-up") > 0;
  options.Whorls = args.Options.count("--whorls") > 0;

  if (args.Options.count("--qsm"))
  {
    return GenerateQSM(args, options);
  }
  const auto tree = treeremodel::GenerateTree(options);
  const std::string out = args.Positional[0];
  // The OBJ streams to its temporary (10^7 branches do not fit in a string); the truth
  // joins it in the same all-or-nothing set.
  treefiles::OutputSet outputs;
  if (!outputs.Add(out, {}, error) ||
    (args.Options.count("--truth") && !outputs.Add(args.Options["--truth"], {}, error)))
  {
    return Fail(error);
  }
  const std::string objTemporary = outputs.Temporary(out);
  if (objTemporary.empty() || !treeremodel::WriteXfrogObjFile(tree, options, objTemporary, error))
  {
    return Fail("cannot write " + out);
  }
  if (args.Options.count("--truth"))
  {
    nlohmann::json truth;
    truth["levels"] = tree.LevelNames;
    truth["branches"] = nlohmann::json::array();
    for (const auto& b : tree.Branches)
    {
      truth["branches"].push_back({ { "name", b.Name },
        { "level", b.Level },
        { "parent", b.Parent },
        { "attachPoint", { b.AttachPoint.x, b.AttachPoint.y, b.AttachPoint.z } },
        { "sections", b.Joints.size() } });
    }
    truth["leaves"] = tree.NumLeaves;
    const std::string truthTemporary = outputs.Temporary(args.Options["--truth"]);
    if (truthTemporary.empty() ||
      !WriteText(
        truthTemporary, truth.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n"))
    {
      return Fail("cannot write " + args.Options["--truth"]);
    }
  }
  if (!outputs.Commit(error))
  {
    return Fail(error);
  }
  std::cout << "generated " << tree.Branches.size() << " branches over " << tree.LevelNames.size()
            << " levels -> " << out << "\n";
  return 0;
}

bool ParseNumber(const std::string& text, double& value)
{
  std::istringstream in(text);
  in >> value;
  return in && in.peek() == std::char_traits<char>::eof() && std::isfinite(value);
}

/// Parses WIDTHxHEIGHT into `width` and `height` (each 1 to 8192).
bool ParseSize(const std::string& text, int& width, int& height)
{
  char x = 0, extra = 0;
  std::istringstream in(text);
  return (in >> width >> x >> height) && x == 'x' && !(in >> extra) && width >= 1 && height >= 1 &&
    width <= 8192 && height <= 8192;
}

/// Parses a whole number in [1, 1e6].
bool ParseCount(const std::string& text, int& count)
{
  double n = 0.0;
  if (!ParseNumber(text, n) || n < 1 || n != std::floor(n) || n > 1e6)
  {
    return false;
  }
  count = static_cast<int>(n);
  return true;
}

/// The mesh FILE names: the remodelled, skinned base mesh (an .obj remodelled here,
/// or a .vtp written by remodel --mesh), or with `ownFaces` an .obj's own branch
/// faces. Null, with the errors collected, when nothing drawable comes out.
vtkSmartPointer<vtkPolyData> LoadMesh(const std::string& file,
  bool ownFaces,
  ErrorCollector& errors,
  std::string& error)
{
  vtkSmartPointer<vtkPolyData> mesh;
  if (!treefiles::CheckInputFile(file, error))
  {
    return nullptr;
  }
  if (EndsWithNoCase(file, ".vtp"))
  {
    vtkNew<vtkXMLPolyDataReader> reader;
    errors.Watch(reader);
    reader->SetFileName(file.c_str());
    reader->Update();
    mesh = reader->GetOutput();
    ownFaces = false; // a .vtp is already the remodelled mesh
  }
  else
  {
    vtkSmartPointer<vtkAlgorithm> reader = NewTreeFileReader(file);
    errors.Watch(reader);
    ownFaces = ownFaces && !IsQSMFile(file); // a QSM has no faces: its base mesh is drawn
    if (ownFaces)
    {
      reader->Update();
      mesh = vtkPolyData::SafeDownCast(reader->GetOutputDataObject(0)); // branches only
    }
    else
    {
      vtkNew<vtkTreeRemodeler> remodeler;
      errors.Watch(remodeler);
      remodeler->SetInputConnection(reader->GetOutputPort(0));
      remodeler->Update();
      mesh = remodeler->GetOutput();
    }
  }
  if (!errors.Errors.empty() || !mesh || mesh->GetNumberOfCells() == 0)
  {
    error = "nothing to render in " + file;
    return nullptr;
  }
  if (!ownFaces && !mesh->GetFieldData()->GetArray("FaceBones"))
  {
    errors.Errors.clear();
    error = file + " is not a remodelled mesh (no FaceBones); write one with remodel --mesh";
    return nullptr;
  }
  // A saved tree is hostile input: every index it holds is checked before anything follows
  // one (the bounds, the mapper, the animator).
  std::string invalid;
  if (!ownFaces && !treeremodel::ValidateRemodelledTree(mesh, treeremodel::AllTreeParts, invalid))
  {
    error = file + ": not a valid remodelled tree: " + invalid;
    return nullptr;
  }
  return mesh;
}

/// A tree OpenGL can draw in float: finite, between 1e-18 and 1e30 across, no farther than
/// 1e30 from the origin (smaller trees vanish in the depth range, larger overflow).
bool DrawableSize(double diagonal, const double centre[3], std::string& error)
{
  const double far = std::max({ std::fabs(centre[0]), std::fabs(centre[1]), std::fabs(centre[2]) });
  if (!std::isfinite(diagonal) || !std::isfinite(far))
  {
    error = "nothing to draw: the points are not finite";
    return false;
  }
  if (diagonal < 1e-18 || diagonal > 1e30 || far > 1e30)
  {
    std::ostringstream why;
    why << "nothing can be drawn: the tree is " << diagonal << " across, " << far
        << " from the origin; float rendering needs 1e-18 to 1e30 (scale the tree)";
    error = why.str();
    return false;
  }
  return true;
}

/// Reads --wind (default 1) into `wind`; false with a message when it is not a
/// number in [0, 100] (vtkWindAnimator's range).
bool ParseWind(Arguments& args, double& wind, std::string& error)
{
  wind = 1.0;
  if (args.Options.count("--wind") &&
    (!ParseNumber(args.Options["--wind"], wind) || wind < 0.0 || wind > 100.0))
  {
    error = "--wind needs a strength from 0 to 100, got '" + args.Options["--wind"] + "'";
    return false;
  }
  return true;
}

int Render(int argc, char* argv[])
{
  Arguments args;
  std::string error;
  if (!ParseArguments(argc,
        argv,
        { "--distance", "--size", "--frames", "--image", "--time", "--wind" },
        { "--static", "--json" },
        args,
        error) ||
    args.Positional.size() != 1)
  {
    return Fail(error.empty() ? std::string("render needs exactly one FILE\n") + Usage : error);
  }
  const std::string file = args.Positional[0];
  const bool isStatic = args.Options.count("--static") > 0;
  {
    treefiles::OutputSet image; // checked before the work: never over the input or a device
    if (args.Options.count("--image") && !image.Add(args.Options["--image"], { file }, error))
    {
      return Fail(error);
    }
  }
  int width = 400, height = 500, frames = 10;
  if (args.Options.count("--size") && !ParseSize(args.Options["--size"], width, height))
  {
    return Fail("--size needs WIDTHxHEIGHT, e.g. 400x500, got '" + args.Options["--size"] + "'");
  }
  if (args.Options.count("--frames") && !ParseCount(args.Options["--frames"], frames))
  {
    return Fail("--frames needs a positive whole number, got '" + args.Options["--frames"] + "'");
  }
  double distance = 0.0;
  if (args.Options.count("--distance") &&
    (!ParseNumber(args.Options["--distance"], distance) || distance <= 0.0))
  {
    return Fail("--distance needs a positive number, got '" + args.Options["--distance"] + "'");
  }
  // --wind alone poses the tree at time 0.
  const bool animated = args.Options.count("--time") || args.Options.count("--wind");
  double time = 0.0, wind = 0.0;
  if (args.Options.count("--time") && !ParseNumber(args.Options["--time"], time))
  {
    return Fail("--time needs a number of seconds, got '" + args.Options["--time"] + "'");
  }
  if (animated && !ParseWind(args, wind, error))
  {
    return Fail(error);
  }

  // The mesh to draw: the remodelled base mesh, or with --static the file's own faces
  // (posed, --static needs the remodelled mesh: the file's faces have no weights).
  vtkNew<ErrorCollector> errors;
  vtkSmartPointer<vtkPolyData> mesh = LoadMesh(file, isStatic && !animated, *errors, error);
  if (!mesh)
  {
    return FailAll(*errors, error, file);
  }

  treerender::Scene scene(width, height);
  vtkSmartPointer<vtkPolyDataMapper> mapper;
  vtkTreeTessellationMapper* tessellation = nullptr;
  if (isStatic)
  {
    mapper = vtkSmartPointer<vtkPolyDataMapper>::New();
  }
  else
  {
    auto t = vtkSmartPointer<vtkTreeTessellationMapper>::New();
    tessellation = t;
    mapper = t;
  }
  // Animated: skinned mesh -> wind animator (-> CPU deformer for --static) -> mapper,
  // and time T requested through the pipeline, as an animation would.
  vtkNew<vtkWindAnimator> animator;
  vtkNew<vtkSkinDeformer> deformer;
  vtkAlgorithm* last = nullptr;
  if (animated)
  {
    errors->Watch(animator);
    animator->SetInputData(mesh);
    animator->SetWindStrength(wind);
    last = animator;
    if (isStatic)
    {
      errors->Watch(deformer);
      deformer->SetInputConnection(animator->GetOutputPort());
      last = deformer;
    }
    mapper->SetInputConnection(last->GetOutputPort());
    last->UpdateTimeStep(time);
    if (!errors->Errors.empty())
    {
      return FailAll(*errors, "cannot pose " + file, file);
    }
  }
  else
  {
    mapper->SetInputData(mesh);
  }
  mapper->ScalarVisibilityOff();
  scene.Actor->SetMapper(mapper);
  double centre[3];
  const double diagonal = treerender::CentreAndDiagonal(mesh, centre); // the rest pose's
  if (!DrawableSize(diagonal, centre, error))
  {
    return Fail(file + ": " + error);
  }
  if (distance <= 0.0)
  {
    distance = 1.5 * diagonal;
  }
  treerender::PlaceCamera(scene.Renderer, centre, distance, treerender::TreeUpAxis(mesh));
  const double fps = treerender::TimeFrames(scene.Window, frames);
  if (!errors->Errors.empty())
  {
    return FailAll(*errors, "cannot render " + file, file);
  }

  const long long baseTriangles = treerender::TriangleCount(mesh);
  long long primitives = baseTriangles;
  bool tessellated = false, posed = false;
  if (tessellation)
  {
    primitives = static_cast<long long>(tessellation->GetLastPrimitivesGenerated());
    tessellated = tessellation->GetLastDrawTessellated();
    posed = tessellation->GetLastDrawPosed();
    if (tessellated && primitives == 0)
    {
      return Fail(file + ": nothing was drawn (every face culled or outside the view)");
    }
  }
  else if (animated)
  {
    // Posed on the CPU: the deformer consumed the animator's BonePose.
    vtkPolyData* drawn = deformer->GetOutput();
    posed = drawn->GetNumberOfPoints() == mesh->GetNumberOfPoints() &&
      animator->GetOutput()->GetFieldData()->GetArray("BonePose") &&
      !drawn->GetFieldData()->GetArray("BonePose");
  }

  if (args.Options.count("--image") &&
    !treerender::WriteWindowPng(scene.Window, args.Options["--image"], error, { file }))
  {
    return Fail(error);
  }

  if (args.Options.count("--json"))
  {
    nlohmann::json j;
    j["file"] = file;
    j["mode"] = isStatic ? "static" : "tessellated";
    j["tessellated"] = tessellated;
    j["distance"] = distance;
    j["diagonal"] = diagonal;
    j["size"] = { width, height };
    j["frames"] = frames;
    j["fps"] = fps;
    j["primitives"] = primitives;
    j["triangles_base"] = baseTriangles;
    // The time the animator actually posed at (the pipeline's request), not the option.
    j["time"] = animated ? nlohmann::json(animator->GetLastTime()) : nlohmann::json(nullptr);
    j["wind"] = animated ? nlohmann::json(wind) : nlohmann::json(nullptr);
    j["posed"] = posed;
    std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  }
  else
  {
    std::cout << (isStatic ? "static"
                           : (tessellated ? "tessellated" : "base mesh (no tessellation)"))
              << (posed ? ", posed" : "") << ": " << primitives << " primitives (" << baseTriangles
              << " base triangles), " << fps << " frames/s over " << frames
              << " frames at distance " << distance << " (bounds diagonal " << diagonal << ")";
    if (animated)
    {
      std::cout << ", time " << animator->GetLastTime() << " s, wind " << wind;
    }
    std::cout << "\n";
  }
  return 0;
}

int Animate(int argc, char* argv[])
{
  Arguments args;
  std::string error;
  if (!ParseArguments(argc,
        argv,
        { "--frames", "--out", "--fps", "--wind", "--distance", "--size" },
        {},
        args,
        error) ||
    args.Positional.size() != 1)
  {
    return Fail(error.empty() ? std::string("animate needs exactly one FILE\n") + Usage : error);
  }
  const std::string file = args.Positional[0];
  int frames = 0, width = 400, height = 500;
  if (!args.Options.count("--frames") || !ParseCount(args.Options["--frames"], frames))
  {
    return Fail("animate needs --frames N, a positive whole number");
  }
  if (!args.Options.count("--out") || args.Options["--out"].empty())
  {
    return Fail("animate needs --out DIR");
  }
  const std::string out = args.Options["--out"];
  if (args.Options.count("--size") && !ParseSize(args.Options["--size"], width, height))
  {
    return Fail("--size needs WIDTHxHEIGHT, e.g. 400x500, got '" + args.Options["--size"] + "'");
  }
  double fps = 24.0, distance = 0.0, wind = 1.0;
  if (args.Options.count("--fps") &&
    (!ParseNumber(args.Options["--fps"], fps) || fps <= 0.0 || fps > 1e4))
  {
    return Fail("--fps needs a positive number, got '" + args.Options["--fps"] + "'");
  }
  if (args.Options.count("--distance") &&
    (!ParseNumber(args.Options["--distance"], distance) || distance <= 0.0))
  {
    return Fail("--distance needs a positive number, got '" + args.Options["--distance"] + "'");
  }
  if (!ParseWind(args, wind, error))
  {
    return Fail(error);
  }

  // Everything that can fail on the input fails before DIR is touched.
  vtkNew<ErrorCollector> errors;
  vtkSmartPointer<vtkPolyData> mesh = LoadMesh(file, false, *errors, error);
  if (!mesh)
  {
    return FailAll(*errors, error, file);
  }
  vtkNew<vtkWindAnimator> animator;
  errors->Watch(animator);
  animator->SetInputData(mesh);
  animator->SetWindStrength(wind);
  animator->UpdateTimeStep(0.0);
  if (!errors->Errors.empty())
  {
    return FailAll(*errors, "cannot pose " + file, file);
  }
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec || !std::filesystem::is_directory(out))
  {
    return Fail("cannot create the directory " + out + (ec ? ": " + ec.message() : ""));
  }

  treerender::Scene scene(width, height);
  vtkNew<vtkTreeTessellationMapper> mapper;
  mapper->SetInputConnection(animator->GetOutputPort());
  mapper->ScalarVisibilityOff();
  scene.Actor->SetMapper(mapper);
  double centre[3];
  const double diagonal = treerender::CentreAndDiagonal(mesh, centre);
  if (!DrawableSize(diagonal, centre, error))
  {
    return Fail(file + ": " + error);
  }
  if (distance <= 0.0)
  {
    distance = 1.5 * diagonal;
  }
  // Fixed: the tree moves, not the view.
  treerender::PlaceCamera(scene.Renderer, centre, distance, treerender::TreeUpAxis(mesh));
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i)
  {
    animator->UpdateTimeStep(i / fps);
    scene.Renderer->ResetCameraClippingRange(); // posed twigs may leave the rest bounds
    scene.Window->Render();
    if (!errors->Errors.empty())
    {
      return FailAll(*errors, "cannot render " + file, file);
    }
    // The standard path (no OpenGL 4 tessellation) would draw the rest pose N times.
    if (!mapper->GetLastDrawPosed())
    {
      return Fail("frame " + std::to_string(i) + " was not drawn posed (no tessellation?)");
    }
    std::ostringstream name;
    name << "frame_" << std::setw(4) << std::setfill('0') << i << ".png";
    if (!treerender::WriteWindowPng(
          scene.Window, (std::filesystem::path(out) / name.str()).string(), error))
    {
      return Fail(error);
    }
    std::cerr << "frame " << i + 1 << "/" << frames << "\n";
  }
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << frames << " frames (" << frames / fps << " s of animation at " << fps
            << " frames/s, wind " << wind << ") -> " << out << "/frame_*.png in " << seconds
            << " s\n";
  return 0;
}
} // namespace

int main(int argc, char* argv[])
{
  if (argc < 2)
  {
    std::cerr << Usage;
    return 2;
  }
  const std::string command = argv[1];
  if (command == "info")
  {
    return Info(argc, argv);
  }
  if (command == "render")
  {
    return Render(argc, argv);
  }
  if (command == "animate")
  {
    return Animate(argc, argv);
  }
  if (command == "remodel")
  {
    return Remodel(argc, argv);
  }
  if (command == "generate")
  {
    return Generate(argc, argv);
  }
  if (command == "--help" || command == "-h" || command == "help")
  {
    std::cout << Usage;
    return 0;
  }
  std::cerr << "tree-remodel: error: unknown command '" << command << "'\n" << Usage;
  return 2;
}
