// SPDX-License-Identifier: BSD-3-Clause
// tree-remodel: command-line front end of the TreeRemodel filters.
//
//   tree-remodel info FILE [--levels A,B,C] [--json] [--separate-trees]
//   tree-remodel remodel FILE [--levels A,B,C] [--no-simplify] [--drop-orphans]
//                        [--file-widths] [--skeleton S.vtp] [--mesh M.vtp]
//   tree-remodel generate OUT.obj [--branches N] [--levels L] [--seed S]
//                        [--layout quads|triangles|tube|arbaro] [--names xfrog|lower|upper]
//                        [--leaves] [--z-up] [--whorls] [--truth TRUTH.json]
//   tree-remodel render FILE [--distance D] [--size WxH] [--frames N] [--image OUT.png]
//                        [--time T] [--wind S] [--static] [--json]
//   tree-remodel animate FILE --frames N --out DIR [--fps F] [--wind S] [--distance D]
//                        [--size WxH]
//   tree-remodel export FILE OUT.glb|OUT.gltf [--level N | --distance D] [--wind S]
//                        [--seconds T] [--fps F] [--loop] [--max-joints N]
//                        [--leaves L.vtp | --no-leaves] [--normal-map]
//
// Errors go to stderr and the exit status is non-zero. Outputs are written to a
// temporary file next to the target and renamed, so a failure never leaves a
// half-written file.

#include "vtkAlgorithm.h"
#include "vtkBranchWrapper.h"
#include "vtkCell.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkDemandDrivenPipeline.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkSkeletonExtractor.h"
#include "vtkSkinDeformer.h"
#include "vtkStringArray.h"
#include "vtkTreeForestReader.h"
#include "vtkTreeGLTFWriter.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkTreeTessellationMapper.h"
#include "vtkWindAnimator.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"
#include "vtkXMLWriter.h"
#include "vtkXfrogReader.h"

#include "QSMGenerator.h"
#include "QSMMatFile.h"
#include "SkeletonArrays.h"
#include "ThreadCount.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"
#include "TreeFaceBones.h"
#include "TreeFileReader.h"
#include "TreeFilterMessages.h"
#include "TreeForestFiles.h"
#include "TreeGenerator.h"
#include "TreeLeafActor.h"
#include "TreeMapperOptions.h"
#include "TreeOutputFiles.h"
#include "TreeRenderTiming.h"
#include "TreeWindowImage.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#if defined(__GLIBC__)
#include <malloc.h> // mallopt
#endif

namespace
{
constexpr const char* Usage =
  "usage:\n"
  "  tree-remodel info FILE [--levels A,B,C] [--json] [--separate-trees] [--no-split-trees]\n"
  "                       [--strict]\n"
  "      FILE may also be a .vtp that remodel wrote (--mesh, --skeleton or --leaves): its\n"
  "      kind and counts, checked as the filters check it.\n"
  "  tree-remodel remodel FILE [--levels A,B,C] [--no-simplify] [--drop-orphans]\n"
  "                       [--file-widths | --expression1-widths] [--skeleton S.vtp]\n"
  "                       [--mesh M.vtp [--leaves L.vtp]] [--separate-trees] [--strict]\n"
  "                       [--no-split-trees] [--compress lz4|zlib|none]\n"
  "      FILE may be a forest: a directory of tree files, a list file (one path a line) or\n"
  "      a placement table (CSV: file,x,y,z[,rotation,scale]); the outputs are then .vtpc\n"
  "      (or multiblock .vtm) forests, trees that fail are listed and skipped, or with --strict "
  "fail the run;\n"
  "      a forest of which no tree loads always fails. A file of several trees in a forest\n"
  "      (a QSM plot, an OBJ of several trunks) gives one tree per trunk; --no-split-trees\n"
  "      keeps it one tree, its trunks told apart by TreeId (as a single FILE always is).\n"
  "      info counts the forest's trees, the distinct source trees and the files read.\n"
  "  tree-remodel generate DIR --forest N [--instances M] [tree options]   (N trees and\n"
  "                       DIR/forest.csv planting M copies of them)\n"
  "  tree-remodel generate OUT.obj [--branches N] [--levels L] [--seed S]\n"
  "                       [--layout quads|triangles|tube|arbaro] [--names xfrog|lower|upper]\n"
  "                       [--leaves] [--z-up] [--whorls] [--truth TRUTH.json] [--trees N]\n"
  "                       [--ring N] [--tip open|apex|polygon|fan] [--cap-base]\n"
  "                       [--grouping branch|none|object]   (with --layout tube)\n"
  "                       [--qsm simpleforest|archi|treeqsm [--oddities] [--shuffle]\n"
  "                        [--offset X,Y,Z] [--scale S]]   (a QSM cylinder table instead;\n"
  "                        treeqsm to OUT.mat: TreeQSM's own .mat, the QSM struct)\n"
  "  tree-remodel render FILE [--distance D] [--size WxH] [--frames N] [--image OUT.png]\n"
  "                       [--time T] [--wind S] [--static] [--json]\n"
  "                       [--leaves L.vtp | --no-leaves] [mapper options]\n"
  "  tree-remodel animate FILE --frames N --out DIR [--fps F] [--wind S] [--distance D]\n"
  "                       [--size WxH] [--leaves L.vtp | --no-leaves] [mapper options]\n"
  "      mapper options: [--max-level N] [--max-distance D] [--start-distance D]\n"
  "                       [--cull LEVEL=D ...] [--no-cull] [--no-tessellation]\n"
  "                       [--displacement S] [--leaf-thinning D | --no-leaf-thinning]\n"
  "                       (D: world units, or Nd = N bounding diagonals). Default: level\n"
  "                       64, fall-off 0.6, the lowest level culled beyond 2d and the next\n"
  "                       beyond 3d (the paper's set-up); leaves thinned from 1d on.\n"
  "  tree-remodel export FILE OUT.glb|OUT.gltf [--level N | --distance D] [--wind S]\n"
  "                       [--seconds T] [--fps F] [--loop] [--max-joints N]\n"
  "                       [--leaves L.vtp | --no-leaves] [--normal-map] [--strict]\n"
  "                       [--no-split-trees]\n"
  "      glTF 2.0 of the remodelled tree: skinned mesh, one joint per bone, and with --wind\n"
  "      or --seconds a wind clip (default 4 s at 24 keyframes/s, strength 1); --level and\n"
  "      --distance export the CPU refinement (vtkTreeRefinement) instead of the base mesh.\n"
  "      The leaves (an .obj's, or --leaves L.vtp) are a second primitive on the same skin;\n"
  "      --normal-map bakes a bark normal map from the displacement map.\n"
  "      FILE may be a forest (as remodel takes it): one scene, one mesh per source tree,\n"
  "      a skin and a skeleton placed by its row per tree, failed trees skipped and named\n"
  "      (--strict: an error). --level N refines every source mesh as for one tree;\n"
  "      --distance D each tree as seen from D (world units) from its own centre, the\n"
  "      trees of one source and scale sharing one mesh. No --leaves L.vtp there: a\n"
  "      forest's leaves come from its .obj files (--no-leaves leaves them out).\n"
  "      FILE: an Xfrog .obj or a QSM cylinder table (.csv: SimpleForest, rTwig, aRchi;\n"
  "      .txt: TreeQSM's text export; .mat: TreeQSM's own file), remodelled on the fly, or a\n"
  "      remodelled .vtp (remodel --mesh).\n"
  "      A file may hold several trees (one trunk each); a QSM table of several needs\n"
  "      --separate-trees (info, remodel, render, animate).\n"
  "      Draws offscreen with vtkTreeTessellationMapper, the camera D world units from the\n"
  "      centre of the tree's bounds (default 1.5 x their diagonal); --static draws the\n"
  "      .obj's own branch faces with vtkPolyDataMapper instead (the baseline).\n"
  "      --time T poses the tree in the wind (vtkWindAnimator) at T seconds, with wind\n"
  "      strength S (default 1); with --static the remodelled base mesh is posed on the\n"
  "      CPU (vtkSkinDeformer). animate writes DIR/frame_0000.png ... at times i / F\n"
  "      (default F = 24 frames per second).\n"
  "  Every command takes --threads N: at most N threads in each stage and across the\n"
  "      trees of a forest (default: every core).\n";

/// Collects VTK errors so they reach stderr once, cleanly, without VTK's banner. Unlike its
/// base, keeps the executive's own errors (a wrong input type), all but its "returned failure
/// for request" dump, which repeats the algorithm's error in pipeline jargon.
class ErrorCollector : public treeremodel::MessageRecorder
{
public:
  static ErrorCollector* New() { return new ErrorCollector; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    if (!data || std::strstr(static_cast<const char*>(data), "returned failure for request"))
    {
      return;
    }
    (event == vtkCommand::ErrorEvent ? this->Errors : this->Warnings)
      .push_back(treeremodel::MessageText(data));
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
      const std::string value = argv[++i];
      // --cull repeats (one level each); every other option keeps its last value.
      args.Options[arg] =
        arg == "--cull" && args.Options.count(arg) ? args.Options[arg] + "," + value : value;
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

/// `--compress`: VTK's XML compressors. LZ4 by default: it writes several times faster than
/// zlib for files about a third larger (docs/benchmarks.md), and every VTK reader since 8.0
/// reads it.
int CompressorOf(const std::string& name)
{
  return name == "zlib" ? vtkXMLWriter::ZLIB
    : name == "none"    ? vtkXMLWriter::NONE
    : name == "lz4"     ? vtkXMLWriter::LZ4
                        : -1;
}

/// Writes `data` as VTK XML to `file` (a temporary of a treefiles::OutputSet): appended raw
/// binary (not base64), compressed with `compressor` (a vtkXMLWriter::CompressorType).
bool WritePolyData(vtkPolyData* data, const std::string& file, int compressor = vtkXMLWriter::LZ4)
{
  vtkNew<vtkXMLPolyDataWriter> writer;
  writer->SetFileName(file.c_str());
  writer->SetInputData(data);
  writer->SetDataModeToAppended();
  writer->EncodeAppendedDataOff();
  writer->SetCompressorType(compressor);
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

/// The trees of a skeleton (vtkSkeletonExtractor's or vtkQSMReader's output): per tree its
/// trunk, branch and bone counts, the trunk's base and the tree's height (its extent along
/// the trunk, base to tip).
nlohmann::json TreeList(vtkPolyData* skeleton)
{
  nlohmann::json trees = nlohmann::json::array();
  vtkFieldData* fd = skeleton->GetFieldData();
  auto* names = vtkStringArray::SafeDownCast(fd->GetAbstractArray(treeremodel::arrays::BranchName));
  vtkDataArray* branchTree = fd->GetArray(treeremodel::arrays::BranchTreeId);
  vtkDataArray* parent = fd->GetArray(treeremodel::arrays::BranchParent);
  vtkDataArray* firstBone = fd->GetArray(treeremodel::arrays::BranchFirstBone);
  vtkDataArray* boneTree = skeleton->GetCellData()->GetArray(treeremodel::arrays::TreeId);
  if (!names || !branchTree || !parent || !firstBone || !boneTree)
  {
    return trees;
  }
  std::vector<vtkIdType> bones;
  for (vtkIdType k = 0; k < boneTree->GetNumberOfTuples(); ++k)
  {
    const auto t = static_cast<std::size_t>(boneTree->GetComponent(k, 0));
    bones.resize(std::max(bones.size(), t + 1), 0);
    ++bones[t];
  }
  std::vector<vtkIdType> branches(bones.size(), 0);
  std::vector<double> lowest(bones.size(), 0.0), highest(bones.size(), 0.0);
  std::vector<double> axis(3 * bones.size(), 0.0), base(3 * bones.size(), 0.0);
  for (vtkIdType b = 0; b < names->GetNumberOfValues(); ++b)
  {
    const auto t = static_cast<std::size_t>(branchTree->GetComponent(b, 0));
    if (t >= bones.size())
    {
      continue;
    }
    ++branches[t];
    if (parent->GetComponent(b, 0) < 0)
    {
      // The trunk's first bone gives its base and its direction (the tree's up).
      vtkCell* bone = skeleton->GetCell(static_cast<vtkIdType>(firstBone->GetComponent(b, 0)));
      double p0[3], p1[3];
      skeleton->GetPoint(bone->GetPointId(0), p0);
      skeleton->GetPoint(bone->GetPointId(1), p1);
      const double d[3] = { p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2] };
      const double l = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
      for (int i = 0; i < 3; ++i)
      {
        base[3 * t + i] = p0[i];
        axis[3 * t + i] = l > 0.0 ? d[i] / l : (i == 2 ? 1.0 : 0.0);
      }
      trees.push_back({ { "id", static_cast<int>(t) }, { "trunk", names->GetValue(b) } });
    }
  }
  for (vtkIdType c = 0; c < skeleton->GetNumberOfCells(); ++c)
  {
    const auto t = static_cast<std::size_t>(boneTree->GetComponent(c, 0));
    vtkCell* bone = skeleton->GetCell(c);
    for (int e = 0; e < 2 && t < bones.size(); ++e)
    {
      double p[3];
      skeleton->GetPoint(bone->GetPointId(e), p);
      const double h = (p[0] - base[3 * t]) * axis[3 * t] +
        (p[1] - base[3 * t + 1]) * axis[3 * t + 1] + (p[2] - base[3 * t + 2]) * axis[3 * t + 2];
      lowest[t] = std::min(lowest[t], h);
      highest[t] = std::max(highest[t], h);
    }
  }
  for (auto& tree : trees)
  {
    const auto t = static_cast<std::size_t>(tree["id"].get<int>());
    tree["branches"] = branches[t];
    tree["bones"] = bones[t];
    tree["base"] = { base[3 * t], base[3 * t + 1], base[3 * t + 2] };
    tree["height"] = highest[t] - lowest[t];
  }
  return trees;
}

/// Prints TreeList's trees, one line each.
void PrintTreeList(const nlohmann::json& trees)
{
  std::cout << "trees (" << trees.size() << "):\n";
  for (const auto& tree : trees)
  {
    std::cout << "  " << tree["id"].get<int>() << " " << tree["trunk"].get<std::string>() << ": "
              << tree["branches"].get<long long>() << " branches, "
              << tree["bones"].get<long long>() << " bones, height " << tree["height"].get<double>()
              << ", base (" << tree["base"][0].get<double>() << ", "
              << tree["base"][1].get<double>() << ", " << tree["base"][2].get<double>() << ")\n";
  }
}

/// A forest given to info or remodel: a directory, a placement table or a list file.
bool IsForestInput(const std::string& path)
{
  std::error_code ec;
  return std::filesystem::is_directory(path, ec) ||
    (std::filesystem::is_regular_file(path, ec) && vtkTreeForestReader::IsForest(path.c_str()));
}

/// The trees of a forest that are present (the blocks with a partition).
vtkPolyData* ForestTree(vtkPartitionedDataSetCollection* forest, unsigned int block)
{
  vtkPartitionedDataSet* partitions = forest->GetPartitionedDataSet(block);
  return partitions && partitions->GetNumberOfPartitions() > 0
    ? vtkPolyData::SafeDownCast(partitions->GetPartition(0))
    : nullptr;
}

std::string ForestName(vtkPartitionedDataSetCollection* forest, unsigned int block)
{
  vtkInformation* meta = forest->HasMetaData(block) ? forest->GetMetaData(block) : nullptr;
  return meta && meta->Has(vtkCompositeDataSet::NAME()) ? meta->Get(vtkCompositeDataSet::NAME())
                                                        : std::string();
}

std::vector<std::string> ForestFailures(vtkPartitionedDataSetCollection* forest)
{
  std::vector<std::string> failed;
  auto* array = vtkStringArray::SafeDownCast(
    forest->GetFieldData()->GetAbstractArray(treeremodel::arrays::FailedTrees));
  for (vtkIdType i = 0; array && i < array->GetNumberOfValues(); ++i)
  {
    failed.push_back(array->GetValue(i));
  }
  return failed;
}

unsigned int TreesPresent(vtkPartitionedDataSetCollection* forest)
{
  unsigned int present = 0;
  for (unsigned int b = 0; b < forest->GetNumberOfPartitionedDataSets(); ++b)
  {
    present += ForestTree(forest, b) ? 1 : 0;
  }
  return present;
}

void PrintFailures(const std::vector<std::string>& failed)
{
  for (const auto& f : failed)
  {
    std::cout << "failed: " << f << "\n";
  }
}

/// The reader of `info`, `remodel` and `export` of a FOREST: the forest args.Positional[0],
/// --strict, --no-split-trees (a file of several trees stays one tree, told apart by TreeId).
void SetUpForestReader(vtkTreeForestReader* reader, Arguments& args, ErrorCollector* errors)
{
  errors->Watch(reader);
  reader->SetFileName(args.Positional[0].c_str());
  reader->SetStrict(args.Options.count("--strict") > 0);
  reader->SetSplitTrees(args.Options.count("--no-split-trees") == 0);
}

/// "1 tree", "3 trees".
std::string Counted(long long n, const std::string& noun)
{
  return std::to_string(n) + " " + noun + (n == 1 ? "" : "s");
}

/// `last` (the forest's reader, or the remodeler it feeds) updated: its forest (port 0), or
/// null when the pipeline failed or no tree came out ("read", "remodelled": `done`), having
/// printed why, each line naming the forest, the failed trees with it.
vtkPartitionedDataSetCollection* UpdateForest(vtkAlgorithm* last,
  const ErrorCollector& errors,
  const Arguments& args,
  const char* done)
{
  const std::string& name = args.Positional[0];
  last->Update();
  auto* forest = vtkPartitionedDataSetCollection::SafeDownCast(last->GetOutputDataObject(0));
  if (!errors.Errors.empty() || !forest)
  {
    FailAll(errors, std::string("no forest ") + done + " from " + name, name);
    return nullptr;
  }
  if (TreesPresent(forest) == 0)
  {
    const std::vector<std::string> failed = ForestFailures(forest);
    for (const auto& f : failed)
    {
      std::cerr << "tree-remodel: error: tree failed: " << f << "\n";
    }
    Fail(failed.empty() ? "no tree in the forest " + name + " (it names none)"
                        : "no tree of the forest " + name + " could be " + done + " (" +
          std::to_string(failed.size()) + " failed)");
    return nullptr;
  }
  return forest;
}

/// `info FOREST`: the trees, their sources and the failures.
int InfoForest(Arguments& args)
{
  vtkNew<ErrorCollector> errors;
  vtkNew<vtkTreeForestReader> reader;
  SetUpForestReader(reader, args, errors);
  vtkPartitionedDataSetCollection* forest = UpdateForest(reader, *errors, args, "read");
  if (!forest)
  {
    return 1;
  }
  nlohmann::json trees = nlohmann::json::array();
  for (unsigned int b = 0; b < forest->GetNumberOfPartitionedDataSets(); ++b)
  {
    vtkPolyData* tree = ForestTree(forest, b);
    nlohmann::json entry{ { "name", ForestName(forest, b) }, { "loaded", tree != nullptr } };
    if (tree)
    {
      auto* source = vtkStringArray::SafeDownCast(
        tree->GetFieldData()->GetAbstractArray(treeremodel::arrays::TreeSource));
      auto* sourceId = vtkIdTypeArray::SafeDownCast(
        tree->GetFieldData()->GetAbstractArray(treeremodel::arrays::TreeSourceId));
      entry["source"] = source ? std::string(source->GetValue(0)) : std::string();
      entry["sourceId"] = sourceId ? sourceId->GetValue(0) : -1;
      entry["cells"] = tree->GetNumberOfCells();
      if (auto* m = vtkDataArray::SafeDownCast(
            tree->GetFieldData()->GetAbstractArray(treeremodel::arrays::TreePlacement)))
      {
        entry["position"] = {
          m->GetComponent(0, 3), m->GetComponent(0, 7), m->GetComponent(0, 11)
        };
      }
    }
    trees.push_back(entry);
  }
  const std::vector<std::string> failed = ForestFailures(forest);
  // Trees: the forest's blocks; source trees: the distinct ones read (a file of several,
  // split, gives one per tree); source files: the distinct tree files read.
  if (args.Options.count("--json"))
  {
    nlohmann::json out{ { "file", args.Positional[0] },
      { "trees", reader->GetNumberOfTrees() },
      { "sourceTrees", reader->GetNumberOfSources() },
      { "sourceFiles", reader->GetNumberOfSourceFiles() },
      { "splitTrees", reader->GetSplitTrees() },
      { "failed", failed },
      { "forest", trees } };
    std::cout << out.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    return 0;
  }
  std::cout << "forest: " << args.Positional[0] << "\n"
            << "trees: " << reader->GetNumberOfTrees() << " ("
            << Counted(reader->GetNumberOfSources(), "source tree") << " from "
            << Counted(reader->GetNumberOfSourceFiles(), "file") << ", " << failed.size()
            << " failed)\n";
  for (const auto& entry : trees)
  {
    std::cout << "  " << entry["name"].get<std::string>() << ": "
              << (entry["loaded"].get<bool>() ? std::to_string(entry["cells"].get<long long>()) +
                       " cells from " + entry["source"].get<std::string>()
                                              : std::string("failed"))
              << "\n";
  }
  PrintFailures(failed);
  return 0;
}

/// `remodel FOREST`: every tree remodelled (each source once, over the cores), written as
/// forests (.vtpc or .vtm) together or not at all.
int RemodelForest(Arguments& args, int compressor)
{
  std::string error;
  treefiles::ForestOutputSet outputs;
  for (const char* option : { "--skeleton", "--mesh", "--leaves" })
  {
    if (args.Options.count(option) && !outputs.Add(args.Options[option], args.Positional, error))
    {
      return Fail(error);
    }
  }
  vtkNew<ErrorCollector> errors;
  vtkNew<vtkTreeForestReader> reader;
  SetUpForestReader(reader, args, errors);
  vtkNew<vtkTreeRemodeler> remodeler;
  errors->Watch(remodeler);
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  remodeler->SetStrict(reader->GetStrict());
  remodeler->SetSimplify(!args.Options.count("--no-simplify"));
  if (args.Options.count("--drop-orphans"))
  {
    remodeler->SetOrphanPolicy(vtkSkeletonExtractor::DROP_ORPHANS);
  }
  if (args.Options.count("--file-widths"))
  {
    remodeler->SetWidthModel(vtkBranchWrapper::FILE_WIDTHS);
  }
  if (args.Options.count("--expression1-widths"))
  {
    remodeler->SetWidthModel(vtkBranchWrapper::EXPRESSION_1);
  }
  const auto start = std::chrono::steady_clock::now();
  vtkPartitionedDataSetCollection* meshes = UpdateForest(remodeler, *errors, args, "remodelled");
  const double seconds =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!meshes)
  {
    return 1;
  }
  for (const auto& w : errors->Warnings)
  {
    std::cerr << "tree-remodel: warning: " << w << (w.empty() || w.back() != '\n' ? "\n" : "");
  }
  const unsigned int present = TreesPresent(meshes);
  const std::pair<const char*, int> written[] = {
    { "--mesh", 0 }, { "--skeleton", 1 }, { "--leaves", 2 }
  };
  for (const auto& [option, port] : written)
  {
    if (args.Options.count(option) &&
      !outputs.Write(args.Options[option], remodeler->GetForestOutput(port), compressor, error))
    {
      return Fail(error);
    }
  }
  if (!outputs.Commit(error))
  {
    return Fail(error);
  }
  const std::vector<std::string> failed = ForestFailures(meshes);
  std::cout << "forest: " << present << " of " << meshes->GetNumberOfPartitionedDataSets()
            << " trees remodelled (" << reader->GetNumberOfSources()
            << (reader->GetNumberOfSources() == 1 ? " source) in " : " sources) in ") << seconds
            << " s";
  for (const char* option : { "--mesh", "--skeleton", "--leaves" })
  {
    if (args.Options.count(option))
    {
      std::cout << " -> " << args.Options[option];
    }
  }
  std::cout << "\n";
  PrintFailures(failed);
  return 0;
}

/// `info` of a QSM table: cylinders, branches per order, length and volume.
int InfoQSM(Arguments& args)
{
  vtkNew<ErrorCollector> errors;
  vtkNew<vtkQSMReader> reader;
  errors->Watch(reader);
  reader->SetFileName(args.Positional[0].c_str());
  reader->SetSeparateTrees(args.Options.count("--separate-trees") > 0);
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
    out["trees"] = TreeList(reader->GetOutput());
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
  if (reader->GetNumberOfTrees() > 1)
  {
    PrintTreeList(TreeList(reader->GetOutput()));
  }
  for (const auto& w : errors->Warnings)
  {
    std::cerr << "tree-remodel: warning: " << w << "\n";
  }
  return 0;
}

/// `info` of a .vtp that `remodel` wrote: its --mesh, --skeleton or --leaves output, each
/// checked as the filters that read it check it.
int InfoVtp(Arguments& args)
{
  const std::string& file = args.Positional[0];
  std::string error;
  if (!CheckVtpStructure(file, error))
  {
    return Fail(error);
  }
  vtkNew<ErrorCollector> errors;
  vtkNew<vtkXMLPolyDataReader> reader;
  errors->Watch(reader);
  reader->SetFileName(file.c_str());
  reader->Update();
  vtkPolyData* poly = reader->GetOutput();
  if (!errors->Errors.empty())
  {
    return FailAll(*errors, "cannot read " + file, file);
  }
  namespace arrays = treeremodel::arrays;
  vtkFieldData* fields = poly->GetFieldData();
  auto levelsOf = [](vtkDataArray* level)
  {
    double range[2] = { 0.0, -1.0 };
    if (level && level->GetNumberOfTuples() > 0)
    {
      level->GetRange(range, 0);
    }
    return static_cast<long long>(range[1]) + 1;
  };
  nlohmann::ordered_json out; // printed in this order
  out["file"] = file;
  out["kind"] = "";
  out["points"] = poly->GetNumberOfPoints();
  out["cells"] = poly->GetNumberOfCells();
  if (vtkDataArray* leafId = poly->GetCellData()->GetArray(arrays::LeafId))
  {
    std::set<long long> leaves;
    for (vtkIdType c = 0; c < leafId->GetNumberOfTuples(); ++c)
    {
      leaves.insert(static_cast<long long>(leafId->GetComponent(c, 0)));
    }
    out["kind"] = "leaves";
    out["leaves"] = leaves.size();
    out["bones"] = fields->GetArray(arrays::BoneStart)
      ? fields->GetArray(arrays::BoneStart)->GetNumberOfTuples()
      : 0;
  }
  else if (fields->GetArray(arrays::BoneStart) && treeremodel::IsRemodelledMesh(poly))
  {
    if (!treeremodel::ValidateRemodelledTree(poly, treeremodel::AllTreeParts, error))
    {
      return Fail(file + ": not a valid remodelled mesh: " + error);
    }
    out["kind"] = "mesh";
    out["triangles"] = poly->GetNumberOfCells();
    out["bones"] = fields->GetArray(arrays::BoneStart)->GetNumberOfTuples();
    out["levels"] = levelsOf(fields->GetArray(arrays::BoneLevel));
    out["posed"] = fields->GetArray(arrays::BonePose) != nullptr;
  }
  else if (fields->GetAbstractArray(treeremodel::arrays::BranchFirstBone) &&
    fields->GetAbstractArray(arrays::BranchParent))
  {
    treeremodel::Skeleton skeleton;
    if (!treeremodel::SkeletonFromPolyData(poly, skeleton, error))
    {
      return Fail(file + ": not a valid skeleton: " + error);
    }
    int deepest = -1, roots = 0;
    for (const auto& branch : skeleton.Branches)
    {
      deepest = std::max(deepest, branch.Level);
      roots += branch.Parent < 0 ? 1 : 0;
    }
    out["kind"] = "skeleton";
    out["branches"] = skeleton.Branches.size();
    out["bones"] = skeleton.Bones.size();
    out["levels"] = deepest + 1;
    out["trees"] = roots;
  }
  else
  {
    return Fail(file +
      ": not a remodelled tree: no mesh (field BoneStart, cell FaceArea, point BoneIds), skeleton "
      "(field BranchFirstBone, BranchParent) or leaves (cell LeafId) arrays");
  }
  if (args.Options.count("--json"))
  {
    std::cout << out.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
    return 0;
  }
  for (const auto& item : out.items())
  {
    std::cout << std::left << std::setw(11) << (item.key() + ":") << " "
              << (item.value().is_string() ? item.value().get<std::string>() : item.value().dump())
              << "\n";
  }
  return 0;
}

int Info(int argc, char* argv[])
{
  Arguments args;
  std::string error;
  if (!ParseArguments(argc,
        argv,
        { "--levels" },
        { "--json", "--separate-trees", "--no-split-trees", "--strict" },
        args,
        error) ||
    args.Positional.size() != 1)
  {
    return Fail(error.empty() ? std::string("info needs exactly one FILE\n") + Usage : error);
  }
  if (IsForestInput(args.Positional[0]))
  {
    return InfoForest(args);
  }
  if (!treefiles::CheckInputFile(args.Positional[0], error))
  {
    return Fail(error);
  }
  if (IsQSMFile(args.Positional[0]))
  {
    return InfoQSM(args);
  }
  if (EndsWithNoCase(args.Positional[0], ".vtp"))
  {
    return InfoVtp(args);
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
  auto* branchLevel =
    vtkIntArray::SafeDownCast(branches->GetFieldData()->GetArray(treeremodel::arrays::BranchLevel));
  auto* sectionOffset = vtkIntArray::SafeDownCast(
    branches->GetFieldData()->GetArray(treeremodel::arrays::BranchSectionOffset));
  for (vtkIdType b = 0; b < reader->GetNumberOfBranches(); ++b)
  {
    const int level = branchLevel->GetValue(b);
    levelBranches[level]++;
    levelSections[level] += sectionOffset->GetValue(b + 1) - sectionOffset->GetValue(b);
  }

  // Several trunks: which branch belongs to which tree is the skeleton stage's finding.
  nlohmann::json trees = nlohmann::json::array();
  if (numLevels > 0 && levelBranches[0] > 1)
  {
    vtkNew<vtkSkeletonExtractor> skeleton;
    errors->Watch(skeleton);
    skeleton->SetInputConnection(reader->GetOutputPort(0));
    skeleton->Update();
    if (!errors->Errors.empty())
    {
      return FailAll(*errors, "no skeleton built from " + args.Positional[0], args.Positional[0]);
    }
    trees = TreeList(skeleton->GetOutput());
  }
  else if (numLevels > 0)
  {
    // One tree: all of it (bones, base and height would need the skeleton stage).
    auto* names = vtkStringArray::SafeDownCast(
      branches->GetFieldData()->GetAbstractArray(treeremodel::arrays::BranchName));
    for (vtkIdType b = 0; names && b < reader->GetNumberOfBranches(); ++b)
    {
      if (branchLevel->GetValue(b) == 0)
      {
        trees.push_back({ { "id", 0 },
          { "trunk", names->GetValue(b) },
          { "branches", reader->GetNumberOfBranches() } });
      }
    }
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
    out["trees"] = trees;
    out["threads"] = treeremodel::DefaultThreadCount();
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
  if (trees.size() > 1)
  {
    PrintTreeList(trees);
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
        { "--levels", "--skeleton", "--mesh", "--leaves", "--compress" },
        { "--no-simplify",
          "--drop-orphans",
          "--file-widths",
          "--expression1-widths",
          "--separate-trees",
          "--no-split-trees",
          "--strict" },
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
  if (args.Options.count("--leaves") && !args.Options.count("--mesh"))
  {
    return Fail("--leaves L.vtp needs --mesh M.vtp (the leaves hang on the mesh's bones)");
  }
  const int compressor =
    CompressorOf(args.Options.count("--compress") ? args.Options["--compress"] : "lz4");
  if (compressor < 0)
  {
    return Fail("--compress must be zlib, lz4 or none, got '" + args.Options["--compress"] + "'");
  }
  if (IsForestInput(args.Positional[0]))
  {
    return RemodelForest(args, compressor);
  }
  // Outputs are checked before anything runs and written together at the end.
  treefiles::OutputSet outputs;
  if (!treefiles::CheckInputFile(args.Positional[0], error))
  {
    return Fail(error);
  }
  for (const char* option : { "--skeleton", "--mesh", "--leaves" })
  {
    if (args.Options.count(option) && !outputs.Add(args.Options[option], args.Positional, error))
    {
      return Fail(error);
    }
  }
  vtkNew<ErrorCollector> errors;
  const bool isQSM = IsQSMFile(args.Positional[0]);
  vtkSmartPointer<vtkAlgorithm> reader =
    NewTreeFileReader(args.Positional[0], args.Options.count("--separate-trees") > 0);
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
  if (wantMesh && !isQSM)
  {
    // The skeleton first, here, so the reader's mesh can go as soon as the skeleton is built:
    // its release flag frees it once the extractor has run, before the wrap, whose arrays
    // then reuse its memory (issue 19). The remodeler takes the skeleton as its input (the
    // same results as from the reader's output).
    extractor->SetInputConnection(reader->GetOutputPort(0));
    extractor->SetSimplify(simplify);
    extractor->SetOrphanPolicy(orphans);
    vtkDemandDrivenPipeline::SafeDownCast(reader->GetExecutive())->SetReleaseDataFlag(0, 1);
    errors->Watch(extractor);
    remodeler->SetInputConnection(extractor->GetOutputPort());
  }
  else if (wantMesh)
  {
    remodeler->SetInputConnection(reader->GetOutputPort(0));
  }
  if (wantMesh)
  {
    if (reader->GetNumberOfOutputPorts() > 1)
    {
      remodeler->SetLeavesConnection(reader->GetOutputPort(1)); // the Xfrog reader's leaves
    }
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
  vtkPolyData* leaves = remodeler->GetLeavesOutput();
  const std::pair<const char*, vtkPolyData*> written[] = {
    { "--skeleton", skeleton }, { "--mesh", mesh }, { "--leaves", leaves }
  };
  for (const auto& [option, data] : written)
  {
    if (args.Options.count(option))
    {
      const std::string& path = args.Options[option];
      const std::string temporary = outputs.Temporary(path);
      if (temporary.empty() || !WritePolyData(data, temporary, compressor))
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
              << skeleton->GetFieldData()
                   ->GetAbstractArray(treeremodel::arrays::BranchName)
                   ->GetNumberOfValues()
              << " branches -> " << args.Options["--skeleton"] << "\n";
  }
  if (wantMesh)
  {
    std::cout << "mesh: " << mesh->GetNumberOfCells() << " triangles, " << mesh->GetNumberOfPoints()
              << " vertices, " << remodeler->GetTrianglesPerBone() << " triangles per bone -> "
              << args.Options["--mesh"] << "\n";
  }
  if (args.Options.count("--leaves"))
  {
    vtkDataArray* leafIds = leaves->GetCellData()->GetArray(treeremodel::arrays::LeafId);
    std::cout << "leaves: " << (leafIds ? static_cast<vtkIdType>(leafIds->GetRange()[1]) + 1 : 0)
              << " leaves, " << leaves->GetNumberOfCells() << " faces -> "
              << args.Options["--leaves"] << "\n";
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
  const bool mat = treeremodel::IsQSMMatFileName(out);
  if (mat && options.Format != treeremodel::QSMWriteFormat::TreeQSMText)
  {
    return Fail("a .mat is TreeQSM's own file: --qsm treeqsm, not " + format);
  }
  std::vector<std::pair<std::string, std::string>> files;
  if (!mat)
  {
    files.push_back({ out, treeremodel::QSMText(qsm, options) });
  }
  if (args.Options.count("--truth"))
  {
    files.push_back({ args.Options["--truth"], treeremodel::QSMTruthJson(qsm) + "\n" });
  }
  std::string error;
  // TreeQSM's .mat: the text export's table, saved as TreeQSM saves a model; written beside
  // its final name and renamed last, so a failure leaves neither file.
  const std::string matTemporary = out + ".partial";
  if (mat)
  {
    const std::string text = treeremodel::QSMText(qsm, options);
    treeremodel::QSMTable table;
    if (!treeremodel::ParseQSMBuffer(text.data(), text.size(), out, {}, table, error) ||
      !treeremodel::WriteQSMMatFile(table, matTemporary, false, error))
    {
      std::remove(matTemporary.c_str());
      return Fail(error);
    }
  }
  if (!WriteTextFiles(files, error))
  {
    std::remove(matTemporary.c_str());
    return Fail(error);
  }
  if (mat && std::rename(matTemporary.c_str(), out.c_str()) != 0)
  {
    std::remove(matTemporary.c_str());
    if (args.Options.count("--truth"))
    {
      std::remove(args.Options["--truth"].c_str());
    }
    return Fail("cannot write " + out);
  }
  std::cout << "generated " << qsm.Cylinders.size() << " cylinders, " << qsm.Tree.Branches.size()
            << " branches (" << format << ") -> " << out << "\n";
  return 0;
}

/// `generate --forest N DIR`: N trees of seeds S, S+1, ... (DIR/tree-000.obj ...) and
/// DIR/forest.csv, a placement table planting M instances of them (--instances M, default N)
/// on a grid one trunk length apart, each turned and scaled by its row: the ground truth of
/// the forest tests. All of the files are written, or none.
int GenerateForest(Arguments& args, treeremodel::TreeGeneratorOptions options)
{
  auto count = [&args](const char* option, long long high, long long& value)
  {
    const std::string& text = args.Options[option];
    const bool digits = !text.empty() && text.size() <= 9 &&
      std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
    value = digits ? std::stoll(text) : -1;
    return digits && value >= 1 && value <= high;
  };
  long long sources = 0, instances = 0;
  if (!count("--forest", 10000, sources))
  {
    return Fail(
      "--forest must be a whole number from 1 to 10000, got '" + args.Options["--forest"] + "'");
  }
  instances = sources;
  if (args.Options.count("--instances") && !count("--instances", 1000000, instances))
  {
    return Fail("--instances must be a whole number from 1 to 1000000, got '" +
      args.Options["--instances"] + "'");
  }
  if (options.ZUp || args.Options.count("--qsm") || args.Options.count("--truth"))
  {
    return Fail("--forest writes y-up Xfrog trees and its table: no --z-up, --qsm or --truth");
  }
  const std::string dir = args.Positional[0];
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec) && !std::filesystem::create_directory(dir, ec))
  {
    return Fail(dir + ": cannot make the folder: " + ec.message());
  }
  std::string error;
  treefiles::OutputSet outputs;
  std::vector<std::string> files;
  for (long long i = 0; i < sources; ++i)
  {
    char name[32];
    std::snprintf(name, sizeof(name), "tree-%03lld.obj", i);
    files.push_back(name);
    if (!outputs.Add(dir + "/" + name, {}, error))
    {
      return Fail(error);
    }
  }
  const std::string table = dir + "/forest.csv";
  if (!outputs.Add(table, {}, error))
  {
    return Fail(error);
  }
  const std::uint32_t seed = options.Seed;
  std::size_t branches = 0;
  for (long long i = 0; i < sources; ++i)
  {
    options.Seed = seed + static_cast<std::uint32_t>(i);
    const auto tree = treeremodel::GenerateTree(options);
    branches += tree.Branches.size();
    const std::string path = dir + "/" + files[static_cast<std::size_t>(i)];
    const std::string temporary = outputs.Temporary(path);
    if (temporary.empty() || !treeremodel::WriteXfrogObjFile(tree, options, temporary, error))
    {
      return Fail("cannot write " + path);
    }
  }
  const long long columns =
    std::max(1LL, static_cast<long long>(std::ceil(std::sqrt(static_cast<double>(instances)))));
  const double spacing = options.TrunkLength;
  std::ostringstream rows;
  rows << "file,x,y,z,rotation,scale\n";
  rows << std::setprecision(17);
  for (long long k = 0; k < instances; ++k)
  {
    rows << files[static_cast<std::size_t>(k % sources)] << "," << (k % columns) * spacing << ",0,"
         << (k / columns) * spacing << "," << (k * 137) % 360 << ","
         << 0.8 + 0.1 * static_cast<double>(k % 5) << "\n";
  }
  const std::string temporary = outputs.Temporary(table);
  if (temporary.empty() || !WriteText(temporary, rows.str()))
  {
    return Fail("cannot write " + table);
  }
  if (!outputs.Commit(error))
  {
    return Fail(error);
  }
  std::cout << "generated a forest of " << instances << " trees from " << sources << " sources ("
            << branches << " branches) -> " << table << "\n";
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
          "--grouping",
          "--trees",
          "--forest",
          "--instances" },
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
  long long trees = 1;
  if (args.Options.count("--trees") && !wholeNumber("--trees", 1, 100000, trees))
  {
    return Fail(
      "--trees must be a whole number from 1 to 100000, got '" + args.Options["--trees"] + "'");
  }
  options.Trees = static_cast<int>(trees);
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

  if (args.Options.count("--forest"))
  {
    return GenerateForest(args, options);
  }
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
        { "tree", b.Tree },
        { "parent", b.Parent },
        { "attachPoint", { b.AttachPoint.x, b.AttachPoint.y, b.AttachPoint.z } },
        { "sections", b.Joints.size() } });
    }
    truth["leaves"] = tree.NumLeaves;
    truth["trees"] = options.Trees;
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

/// --separate-trees, for render and animate: a QSM table of several trees is read as such.
bool SeparateQSMTrees = false;

/// The mesh FILE names: the remodelled, skinned base mesh (an .obj remodelled here,
/// or a .vtp written by remodel --mesh), or with `ownFaces` an .obj's own branch
/// faces. Null, with the errors collected, when nothing drawable comes out.
vtkSmartPointer<vtkPolyData> LoadMesh(const std::string& file,
  bool ownFaces,
  ErrorCollector& errors,
  std::string& error,
  vtkSmartPointer<vtkPolyData>* leaves = nullptr)
{
  vtkSmartPointer<vtkPolyData> mesh;
  if (!treefiles::CheckInputFile(file, error))
  {
    return nullptr;
  }
  if (EndsWithNoCase(file, ".vtp"))
  {
    if (!CheckVtpStructure(file, error))
    {
      return nullptr;
    }
    vtkNew<vtkXMLPolyDataReader> reader;
    errors.Watch(reader);
    reader->SetFileName(file.c_str());
    reader->Update();
    mesh = reader->GetOutput();
    ownFaces = false; // a .vtp is already the remodelled mesh
  }
  else
  {
    vtkSmartPointer<vtkAlgorithm> reader = NewTreeFileReader(file, SeparateQSMTrees);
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
      if (leaves && reader->GetNumberOfOutputPorts() > 1)
      {
        remodeler->SetLeavesConnection(reader->GetOutputPort(1));
      }
      remodeler->Update();
      mesh = remodeler->GetOutput();
      if (leaves)
      {
        *leaves = remodeler->GetLeavesOutput();
      }
    }
  }
  if (!errors.Errors.empty() || !mesh || mesh->GetNumberOfCells() == 0)
  {
    error = "nothing to render in " + file;
    return nullptr;
  }
  if (!ownFaces && !treeremodel::IsRemodelledMesh(mesh))
  {
    errors.Errors.clear();
    error = file +
      " is not a remodelled mesh (no cell FaceArea and point BoneIds); write one with remodel "
      "--mesh";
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

/// The leaves to draw beside `mesh`: those the remodel of an .obj gave (`fromMesh`), or
/// `--leaves L.vtp` (remodel --leaves output). Null with --no-leaves or without any. Leaves
/// that cannot be posed (no bones: a hand-made file) are refused with an error on stderr,
/// and the bark is drawn alone.
vtkSmartPointer<vtkPolyData> LoadLeaves(Arguments& args,
  const std::string& file,
  vtkPolyData* fromMesh,
  std::string& error)
{
  if (args.Options.count("--no-leaves"))
  {
    return nullptr;
  }
  vtkSmartPointer<vtkPolyData> leaves = fromMesh;
  std::string source = file;
  if (args.Options.count("--leaves"))
  {
    source = args.Options["--leaves"];
    if (!treefiles::CheckInputFile(source, error) || !CheckVtpStructure(source, error))
    {
      return nullptr;
    }
    vtkNew<ErrorCollector> errors;
    vtkNew<vtkXMLPolyDataReader> reader;
    errors->Watch(reader);
    reader->SetFileName(source.c_str());
    reader->Update();
    if (!errors->Errors.empty())
    {
      error = source + ": " + errors->Errors.front();
      return nullptr;
    }
    leaves = reader->GetOutput();
  }
  if (!leaves || leaves->GetNumberOfCells() == 0)
  {
    return nullptr;
  }
  std::string why;
  if (!treerender::LeavesArePoseable(leaves, why))
  {
    std::cerr << "tree-remodel: error: " << source << ": leaves refused: " << why
              << "; drawing the bark only\n";
    return nullptr;
  }
  return leaves;
}

/// LoadMesh, then LoadLeaves (none with `ownFaces`): what render, animate and export draw.
/// 0 when both loaded, else the exit code, the failure reported.
int LoadTreeAndLeaves(Arguments& args,
  const std::string& file,
  bool ownFaces,
  ErrorCollector& errors,
  std::string& error,
  vtkSmartPointer<vtkPolyData>& mesh,
  vtkSmartPointer<vtkPolyData>& leaves)
{
  vtkSmartPointer<vtkPolyData> remodelledLeaves;
  mesh = LoadMesh(file, ownFaces, errors, error, ownFaces ? nullptr : &remodelledLeaves);
  if (!mesh)
  {
    return FailAll(errors, error, file);
  }
  leaves = ownFaces ? nullptr : LoadLeaves(args, file, remodelledLeaves, error);
  return error.empty() ? 0 : Fail(error);
}

std::vector<std::string> Joined(std::vector<std::string> a, const std::vector<std::string>& b)
{
  a.insert(a.end(), b.begin(), b.end());
  return a;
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
        Joined({ "--distance", "--size", "--frames", "--image", "--time", "--wind", "--leaves" },
          treerender::MapperOptions),
        Joined(
          { "--static", "--json", "--separate-trees", "--no-leaves" }, treerender::MapperFlags),
        args,
        error) ||
    args.Positional.size() != 1)
  {
    return Fail(error.empty() ? std::string("render needs exactly one FILE\n") + Usage : error);
  }
  SeparateQSMTrees = args.Options.count("--separate-trees") > 0;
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
  vtkSmartPointer<vtkPolyData> mesh, leaves;
  if (const int failed =
        LoadTreeAndLeaves(args, file, isStatic && !animated, *errors, error, mesh, leaves))
  {
    return failed;
  }
  // What the reader and the remodel warned about (a stray leaf hung on the nearest bone...).
  for (const auto& w : errors->Warnings)
  {
    std::cerr << "tree-remodel: warning: " << w << (w.empty() || w.back() != '\n' ? "\n" : "");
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
  nlohmann::json parameters;
  if (tessellation &&
    !treerender::ApplyMapperOptions(
      args.Options, true, tessellation, mesh, diagonal, parameters, error))
  {
    return Fail(error);
  }
  treerender::PlaceCamera(scene.Renderer, centre, distance, treerender::TreeUpAxis(mesh));
  // The leaves of twigs the mapper culls from this camera go with them.
  treerender::LeafLayer leafLayer;
  if (leaves && tessellation && tessellation->GetTessellation())
  {
    leaves = treerender::LeavesNotCulled(
      leaves.GetPointer(), tessellation, scene.Renderer->GetActiveCamera()->GetPosition());
  }
  std::string leafTexture = "built-in";
  if (leaves)
  {
    // An OBJ's own leaf material (map_Kd, map_d), else the built-in leaf.
    vtkSmartPointer<vtkTexture> texture =
      EndsWithNoCase(file, ".obj") ? treerender::LeafTextureFromObj(file, leafTexture) : nullptr;
    leafTexture = texture ? leafTexture : "built-in";
    leafLayer.Setup(leaves, animated, wind, true, texture);
    leafLayer.SetTime(time, animated ? animator->GetOutput() : nullptr); // the bark's poses
    scene.Renderer->AddActor(leafLayer.Actor);
  }
  // The leaves' level of detail: thinned with distance, culled with their twigs.
  if (!isStatic &&
    !treerender::ApplyLeafOptions(args.Options,
      true,
      leaves ? leafLayer.LeafMapper() : nullptr,
      tessellation,
      diagonal,
      parameters,
      error))
  {
    return Fail(error);
  }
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
    tessellated = tessellation->GetLastDrawTessellated();
    // Untessellated (--no-tessellation, no OpenGL 4): the standard path drew the base mesh.
    primitives = tessellated ? static_cast<long long>(tessellation->GetLastPrimitivesGenerated())
                             : baseTriangles;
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
      animator->GetOutput()->GetFieldData()->GetArray(treeremodel::arrays::BonePose) &&
      !drawn->GetFieldData()->GetArray(treeremodel::arrays::BonePose);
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
    // What the leaf mapper drew in the last frame (after culling and thinning).
    vtkTreeLeafMapper* leafMapper = leaves ? leafLayer.LeafMapper() : nullptr;
    j["leaves"] = leafMapper ? leafMapper->GetLastDrawnLeafCount() : 0;
    j["leaf_triangles"] = leafMapper ? leafMapper->GetLastDrawnLeafTriangles() : 0;
    j["leaf_area"] = leafMapper ? leafMapper->GetLastDrawnCardArea() : 0.0;
    j["leaves_unculled"] = leafMapper ? leafMapper->GetLastUnculledLeafCount() : 0;
    j["leaf_texture"] = leaves ? nlohmann::json(leafTexture) : nlohmann::json(nullptr);
    j["parameters"] = parameters.is_null() ? nlohmann::json(nullptr) : parameters;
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
    if (leaves)
    {
      vtkTreeLeafMapper* leafMapper = leafLayer.LeafMapper();
      std::cout << ", " << (leafMapper ? leafMapper->GetLastDrawnLeafCount() : 0) << " leaves ("
                << (leafMapper ? leafMapper->GetLastDrawnLeafTriangles() : 0) << " triangles)";
    }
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
        Joined({ "--frames", "--out", "--fps", "--wind", "--distance", "--size", "--leaves" },
          treerender::MapperOptions),
        Joined({ "--separate-trees", "--no-leaves" }, treerender::MapperFlags),
        args,
        error) ||
    args.Positional.size() != 1)
  {
    return Fail(error.empty() ? std::string("animate needs exactly one FILE\n") + Usage : error);
  }
  SeparateQSMTrees = args.Options.count("--separate-trees") > 0;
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
  vtkSmartPointer<vtkPolyData> mesh, leaves;
  if (const int failed = LoadTreeAndLeaves(args, file, false, *errors, error, mesh, leaves))
  {
    return failed;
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
  nlohmann::json parameters;
  if (!treerender::ApplyMapperOptions(
        args.Options, true, mapper, mesh, diagonal, parameters, error))
  {
    return Fail(error);
  }
  // Fixed: the tree moves, not the view.
  treerender::PlaceCamera(scene.Renderer, centre, distance, treerender::TreeUpAxis(mesh));
  treerender::LeafLayer leafLayer;
  if (leaves)
  {
    std::string note;
    vtkSmartPointer<vtkTexture> texture =
      EndsWithNoCase(file, ".obj") ? treerender::LeafTextureFromObj(file, note) : nullptr;
    leafLayer.Setup(
      treerender::LeavesNotCulled(
        leaves.GetPointer(), mapper.GetPointer(), scene.Renderer->GetActiveCamera()->GetPosition()),
      true,
      wind,
      true,
      texture);
    scene.Renderer->AddActor(leafLayer.Actor);
  }
  if (!treerender::ApplyLeafOptions(args.Options,
        true,
        leaves ? leafLayer.LeafMapper() : nullptr,
        mapper,
        diagonal,
        parameters,
        error))
  {
    return Fail(error);
  }
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < frames; ++i)
  {
    // Only the levels the mapper can draw from this camera are posed (all in the first frame).
    animator->SetMaximumPosedLevel(mapper->GetDeepestDrawnLevel(scene.Renderer, scene.Actor));
    animator->UpdateTimeStep(i / fps);
    leafLayer.SetTime(i / fps, animator->GetOutput()); // the bark's poses
    scene.Renderer->ResetCameraClippingRange();        // posed twigs may leave the rest bounds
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
/// `export --level N` or `--distance D` of one tree: the CPU refinement the GPU would draw,
/// with every face at its level for a maximum of N (the viewer at the tree's centre), or from
/// render's camera at D. `scale`, for --distance: the uniform scale of a forest tree's
/// placement. D and the refinement's distances are world units, as the forest mapper takes
/// them (its defaults relative to the source's diagonal, whatever the scale), so the tree in
/// its own coordinates is seen from D / scale, with those distances divided by the scale.
/// Null, with the errors in `errors`, where it fails or leaves nothing.
vtkSmartPointer<vtkPolyData> RefineForExport(vtkPolyData* mesh,
  double level,
  double distance,
  double scale,
  ErrorCollector& errors)
{
  vtkNew<vtkTreeRefinement> refine;
  errors.Watch(refine);
  refine->SetInputData(mesh);
  refine->SkinnedOutputOn();
  double centre[3];
  const double diagonal = treerender::CentreAndDiagonal(mesh, centre);
  if (level > 0.0)
  {
    refine->SetMaxTessellationLevel(level);
    refine->SetCameraPosition(centre);
  }
  else
  {
    vtkNew<vtkRenderer> renderer;
    treerender::PlaceCamera(renderer, centre, distance / scale, treerender::TreeUpAxis(mesh));
    refine->SetCameraPosition(renderer->GetActiveCamera()->GetPosition());
    if (scale != 1.0)
    {
      refine->SetMaxTessellationDistance(
        treeremodel::refine::Parameters().MaxDistance(diagonal) / scale);
    }
  }
  refine->Update();
  if (!errors.Errors.empty() || refine->GetOutput()->GetNumberOfPolys() == 0)
  {
    return nullptr;
  }
  auto refined = vtkSmartPointer<vtkPolyData>::New();
  refined->ShallowCopy(refine->GetOutput());
  return refined;
}

/// The uniform scale of a forest tree's TreePlacement: 1 without one, or where it is none
/// (the writer then names the block).
double PlacementScale(vtkPolyData* tree)
{
  auto* m = vtkDataArray::SafeDownCast(
    tree->GetFieldData()->GetAbstractArray(treeremodel::arrays::TreePlacement));
  if (!m || m->GetNumberOfComponents() != 16 || m->GetNumberOfTuples() != 1)
  {
    return 1.0;
  }
  const double x = m->GetComponent(0, 0), y = m->GetComponent(0, 4), z = m->GetComponent(0, 8);
  const double scale = std::sqrt(x * x + y * y + z * z);
  return std::isfinite(scale) && scale > 0.0 ? scale : 1.0;
}

/// `export FOREST --level N | --distance D`: each tree refined by RefineForExport (at its
/// placement's scale for --distance). The trees of one remodel (the remodeler's instances
/// share their points) and one scale share one refined mesh, each with the forest's arrays
/// of its own, so the writer writes that mesh once. `baseTriangles`: of the meshes refined.
/// Null, having printed why (naming the tree), where a refinement fails.
vtkSmartPointer<vtkPartitionedDataSetCollection> RefineForest(
  vtkPartitionedDataSetCollection* trees,
  double level,
  double distance,
  ErrorCollector& errors,
  const std::string& file,
  vtkIdType& baseTriangles)
{
  namespace names = treeremodel::arrays;
  auto refined = vtkSmartPointer<vtkPartitionedDataSetCollection>::New();
  const unsigned int blocks = trees->GetNumberOfPartitionedDataSets();
  refined->SetNumberOfPartitionedDataSets(blocks);
  refined->GetFieldData()->ShallowCopy(trees->GetFieldData());
  std::map<std::pair<vtkObject*, double>, vtkSmartPointer<vtkPolyData>> meshes;
  for (unsigned int b = 0; b < blocks; ++b)
  {
    refined->SetPartitionedDataSet(b, vtkNew<vtkPartitionedDataSet>());
    if (trees->HasMetaData(b))
    {
      refined->GetMetaData(b)->Copy(trees->GetMetaData(b));
    }
    vtkPolyData* tree = ForestTree(trees, b);
    if (!tree)
    {
      continue; // a failed tree: the writer names it
    }
    const double scale = distance > 0.0 ? PlacementScale(tree) : 1.0;
    vtkObject* remodel = tree->GetPoints() ? static_cast<vtkObject*>(tree->GetPoints()) : tree;
    vtkSmartPointer<vtkPolyData>& mesh = meshes[{ remodel, scale }];
    if (!mesh)
    {
      mesh = RefineForExport(tree, level, distance, scale, errors);
      if (!mesh)
      {
        FailAll(errors,
          file + ": tree " + ForestName(trees, b) + ": nothing left to export after the refinement",
          file);
        return nullptr;
      }
      baseTriangles += tree->GetNumberOfPolys();
    }
    vtkNew<vtkPolyData> instance;
    instance->ShallowCopy(mesh);
    vtkNew<vtkFieldData> fields;
    fields->ShallowCopy(mesh->GetFieldData());
    for (const char* name :
      { names::ForestTreeId, names::TreeSourceId, names::TreeSource, names::TreePlacement })
    {
      if (vtkAbstractArray* array = tree->GetFieldData()->GetAbstractArray(name))
      {
        fields->AddArray(array);
      }
    }
    instance->SetFieldData(fields);
    refined->SetPartition(b, 0, instance);
  }
  return refined;
}

/// Writes the glTF into `temporary` and commits it as `out`. On failure every output is
/// abandoned and the errors name `out`, not the temporary. 0, or the exit code.
int WriteAndCommit(vtkTreeGLTFWriter* writer,
  ErrorCollector& errors,
  treefiles::OutputSet& outputs,
  const std::string& temporary,
  const std::string& file,
  const std::string& out)
{
  if (writer->Write() != 1 || writer->GetErrorCode() != 0 || !errors.Errors.empty())
  {
    outputs.Abandon();
    for (std::string& e : errors.Errors) // the user knows the output by its own name
    {
      for (auto at = e.find(temporary); at != std::string::npos; at = e.find(temporary))
      {
        e.replace(at, temporary.size(), out);
      }
    }
    return FailAll(errors, "cannot export " + file + " to " + out, file);
  }
  std::string error;
  return outputs.Commit(error) ? 0 : Fail(error);
}

/// `export FOREST`: the forest's trees remodelled (each source once), refined with --level or
/// --distance (RefineForest), and written as one glTF scene, one mesh per source (per source
/// and scale, refined by distance), a skin and placed skeleton per tree (vtkTreeGLTFWriter).
int ExportForest(Arguments& args,
  treefiles::OutputSet& outputs,
  double seconds,
  double fps,
  double wind,
  int maxJoints,
  double level,
  double distance)
{
  const std::string& file = args.Positional[0];
  const std::string& out = args.Positional[1];
  if (args.Options.count("--leaves"))
  {
    // One leaves .vtp hangs on one remodelled tree's bones; a forest's trees are remodelled
    // here, each with the leaves of its own file.
    return Fail("--leaves L.vtp is for one remodelled .vtp, not a forest (" + file +
      "): a forest's leaves come from its .obj files; --no-leaves leaves them out");
  }
  const auto start = std::chrono::steady_clock::now();
  vtkNew<ErrorCollector> errors;
  vtkNew<vtkTreeForestReader> reader;
  SetUpForestReader(reader, args, errors);
  vtkNew<vtkTreeRemodeler> remodeler;
  errors->Watch(remodeler);
  remodeler->SetInputConnection(reader->GetOutputPort(0));
  remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  remodeler->SetStrict(reader->GetStrict());
  vtkPartitionedDataSetCollection* trees = UpdateForest(remodeler, *errors, args, "remodelled");
  if (!trees)
  {
    return 1;
  }
  vtkSmartPointer<vtkPartitionedDataSetCollection> refined;
  vtkIdType baseTriangles = 0;
  if (level > 0.0 || distance > 0.0)
  {
    refined = RefineForest(trees, level, distance, *errors, file, baseTriangles);
    if (!refined)
    {
      return 1;
    }
  }
  const std::string temporary = outputs.Temporary(out);
  if (temporary.empty())
  {
    return Fail(
      out + ": cannot create a file in " + treefiles::FolderOf(out) + ": " + std::strerror(errno));
  }
  vtkNew<vtkTreeGLTFWriter> writer;
  errors->Watch(writer);
  writer->SetInputData(refined ? refined.GetPointer() : trees);
  writer->SetLeavesData(remodeler->GetForestOutput(2));
  writer->SetExportLeaves(!args.Options.count("--no-leaves"));
  writer->SetFileName(temporary.c_str());
  writer->SetBinary(EndsWithNoCase(out, ".glb") ? 1 : 0);
  writer->SetMaxJoints(maxJoints);
  writer->SetBakeNormalMap(args.Options.count("--normal-map") > 0);
  writer->SetAnimationDuration(seconds);
  writer->SetFramesPerSecond(fps);
  writer->SetLoopAnimation(args.Options.count("--loop") > 0);
  writer->GetWindAnimator()->SetWindStrength(wind);
  if (const int failed = WriteAndCommit(writer, *errors, outputs, temporary, file, out))
  {
    return failed;
  }
  for (const auto& w : errors->Warnings)
  {
    std::cerr << "tree-remodel: warning: " << w << (w.empty() || w.back() != '\n' ? "\n" : "");
  }
  const std::vector<std::string> failed = ForestFailures(trees);
  std::cout << "file:       " << out << "\n"
            << "forest:     " << writer->GetNumberOfInstances() << " of "
            << trees->GetNumberOfPartitionedDataSets() << " trees, " << writer->GetNumberOfMeshes()
            << " meshes (one per source)\n"
            << "triangles:  " << writer->GetNumberOfTriangles() << " in the meshes"
            << (refined ? " (refined from " + std::to_string(baseTriangles) + ")" : std::string())
            << "\n"
            << "joints:     " << writer->GetNumberOfJoints() << " in "
            << writer->GetNumberOfInstances() << " skins\n";
  if (writer->GetNumberOfLeafTriangles() > 0)
  {
    std::cout << "leaves:     " << writer->GetNumberOfLeafTriangles()
              << " triangles in the meshes\n";
  }
  if (seconds > 0.0)
  {
    std::cout << "animation:  " << writer->GetNumberOfKeyframes() << " keyframes over " << seconds
              << " s per tree (wind " << wind << (args.Options.count("--loop") ? ", looped" : "")
              << ")\n";
  }
  std::cout << "time:       "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
            << " s\n";
  PrintFailures(failed);
  return 0;
}

/// `export`: glTF 2.0 through vtkTreeGLTFWriter, written to a temporary and renamed.
int Export(int argc, char* argv[])
{
  Arguments args;
  std::string error;
  if (!ParseArguments(argc,
        argv,
        { "--level", "--distance", "--wind", "--seconds", "--fps", "--max-joints", "--leaves" },
        { "--loop", "--no-leaves", "--normal-map", "--strict", "--no-split-trees" },
        args,
        error) ||
    args.Positional.size() != 2)
  {
    return Fail(
      error.empty() ? std::string("export needs FILE and OUT.glb (or OUT.gltf)\n") + Usage : error);
  }
  const std::string file = args.Positional[0];
  const std::string out = args.Positional[1];
  if (!EndsWithNoCase(out, ".glb") && !EndsWithNoCase(out, ".gltf"))
  {
    return Fail(out + ": the output must end in .glb (binary glTF) or .gltf");
  }
  const bool animate = args.Options.count("--wind") || args.Options.count("--seconds");
  double wind = 1.0, seconds = 4.0, fps = 24.0, maxJoints = 0.0;
  if (!ParseWind(args, wind, error))
  {
    return Fail(error);
  }
  if (args.Options.count("--seconds") &&
    (!ParseNumber(args.Options["--seconds"], seconds) || seconds <= 0.0 || seconds > 3600.0))
  {
    return Fail(
      "--seconds needs a duration from 0 to 3600, got '" + args.Options["--seconds"] + "'");
  }
  if (args.Options.count("--fps") &&
    (!ParseNumber(args.Options["--fps"], fps) || fps < 0.01 || fps > 1000.0))
  {
    return Fail(
      "--fps needs keyframes per second from 0.01 to 1000, got '" + args.Options["--fps"] + "'");
  }
  if (args.Options.count("--max-joints") &&
    (!ParseNumber(args.Options["--max-joints"], maxJoints) || maxJoints < 1 ||
      maxJoints != std::floor(maxJoints) || maxJoints > 65536))
  {
    return Fail("--max-joints needs a whole number from 1 to 65536, got '" +
      args.Options["--max-joints"] + "'");
  }
  double level = 0.0, distance = 0.0;
  if (args.Options.count("--level") && args.Options.count("--distance"))
  {
    return Fail("give --level or --distance, not both");
  }
  if (args.Options.count("--level") &&
    (!ParseNumber(args.Options["--level"], level) || level < 1 || level > 64 ||
      level != std::floor(level)))
  {
    return Fail(
      "--level needs a tessellation level from 1 to 64, got '" + args.Options["--level"] + "'");
  }
  if (args.Options.count("--distance") &&
    (!ParseNumber(args.Options["--distance"], distance) || distance <= 0.0))
  {
    return Fail("--distance needs a positive number, got '" + args.Options["--distance"] + "'");
  }
  treefiles::OutputSet outputs;
  if (!outputs.Add(out, { file }, error))
  {
    return Fail(error);
  }
  if (IsForestInput(file))
  {
    return ExportForest(args,
      outputs,
      animate ? seconds : 0.0,
      fps,
      wind,
      static_cast<int>(maxJoints),
      level,
      distance);
  }
  const auto start = std::chrono::steady_clock::now();
  vtkNew<ErrorCollector> errors;
  // The leaves as render draws them: the .obj's (with its map_Kd/map_d), or --leaves L.vtp.
  vtkSmartPointer<vtkPolyData> mesh, leaves;
  if (const int failed = LoadTreeAndLeaves(args, file, false, *errors, error, mesh, leaves))
  {
    return failed;
  }
  vtkSmartPointer<vtkTexture> leafTexture;
  if (leaves && EndsWithNoCase(file, ".obj"))
  {
    std::string note;
    leafTexture = treerender::LeafTextureFromObj(file, note);
  }
  vtkIdType baseTriangles = mesh->GetNumberOfPolys();
  if (level > 0.0 || distance > 0.0)
  {
    mesh = RefineForExport(mesh, level, distance, 1.0, *errors);
    if (!mesh)
    {
      return FailAll(*errors, file + ": nothing left to export after the refinement", file);
    }
  }
  const std::string temporary = outputs.Temporary(out);
  if (temporary.empty())
  {
    return Fail(
      out + ": cannot create a file in " + treefiles::FolderOf(out) + ": " + std::strerror(errno));
  }
  vtkNew<vtkTreeGLTFWriter> writer;
  errors->Watch(writer);
  writer->SetInputData(mesh);
  writer->SetFileName(temporary.c_str());
  writer->SetBinary(EndsWithNoCase(out, ".glb") ? 1 : 0);
  writer->SetMaxJoints(static_cast<int>(maxJoints));
  writer->SetLeavesData(leaves);
  writer->SetLeafTexture(leafTexture ? leafTexture->GetInput() : nullptr);
  writer->SetBakeNormalMap(args.Options.count("--normal-map") > 0);
  if (animate)
  {
    writer->SetAnimationDuration(seconds);
    writer->SetFramesPerSecond(fps);
    writer->SetLoopAnimation(args.Options.count("--loop") > 0);
    writer->GetWindAnimator()->SetWindStrength(wind);
  }
  if (const int failed = WriteAndCommit(writer, *errors, outputs, temporary, file, out))
  {
    return failed;
  }
  const double elapsed =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  double bounds[6];
  mesh->GetBounds(bounds);
  const double size = std::sqrt((bounds[1] - bounds[0]) * (bounds[1] - bounds[0]) +
    (bounds[3] - bounds[2]) * (bounds[3] - bounds[2]) +
    (bounds[5] - bounds[4]) * (bounds[5] - bounds[4]));
  std::cout << "file:       " << out << "\n"
            << "triangles:  " << writer->GetNumberOfTriangles();
  if (writer->GetNumberOfTriangles() != baseTriangles)
  {
    std::cout << " (refined from " << baseTriangles << ")";
  }
  std::cout << "\n"
            << "vertices:   " << writer->GetNumberOfVertices() << "\n"
            << "joints:     " << writer->GetNumberOfJoints() << "\n";
  if (writer->GetNumberOfLeafTriangles() > 0)
  {
    std::cout << "leaves:     " << treerender::LeafCount(leaves) << " ("
              << writer->GetNumberOfLeafTriangles() << " triangles, "
              << (leafTexture ? "textured" : "leaf green") << ")\n";
  }
  if (writer->GetNumberOfMergedBranches() > 0)
  {
    std::cout << "merged:     " << writer->GetNumberOfMergedBranches()
              << " branches into their parents; largest vertex displacement "
              << writer->GetMergeDisplacementRest() << " in the rest pose";
    if (animate)
    {
      std::cout << ", " << writer->GetMergeDisplacementClip() << " over the clip ("
                << (size > 0.0 ? writer->GetMergeDisplacementClip() / size : 0.0)
                << " of the tree size)";
    }
    std::cout << "\n";
  }
  if (animate)
  {
    std::cout << "animation:  " << writer->GetNumberOfKeyframes() << " keyframes over " << seconds
              << " s (wind " << wind << (args.Options.count("--loop") ? ", looped" : "") << ")\n";
  }
  std::cout << "bytes:      " << std::filesystem::file_size(out) << "\n"
            << "seconds:    " << elapsed << "\n";
  return 0;
}
} // namespace

/// Takes `--threads N` out of the arguments and makes N the default of the thread-count
/// policy (Core/ThreadCount.h) and of vtkSMPTools; false with a message when N is no whole
/// number from 1 to 1024.
bool TakeThreadsOption(std::vector<char*>& args, std::string& error)
{
  for (std::size_t i = 1; i < args.size(); ++i)
  {
    if (std::string(args[i]) != "--threads")
    {
      continue;
    }
    const std::string text = i + 1 < args.size() ? args[i + 1] : "";
    const bool digits = !text.empty() && text.size() <= 4 &&
      std::all_of(text.begin(), text.end(), [](char c) { return c >= '0' && c <= '9'; });
    const int threads = digits ? std::stoi(text) : 0;
    if (threads < 1 || threads > 1024)
    {
      error = "--threads must be a whole number from 1 to 1024, got '" + text + "'";
      return false;
    }
    treeremodel::SetDefaultThreadCount(threads);
    // One thread is VTK's sequential backend: TBB limited to one worker warns on every
    // parallel loop that asks for more.
    if (threads > 1 || !vtkSMPTools::SetBackend("Sequential"))
    {
      vtkSMPTools::Initialize(threads);
    }
    args.erase(args.begin() + static_cast<std::ptrdiff_t>(i),
      args.begin() + static_cast<std::ptrdiff_t>(i) + 2);
    --i;
  }
  return true;
}

int main(int argc, char* argv[])
{
#if defined(__GLIBC__)
  // Arrays of a few to tens of MB come and go stage after stage. glibc raises its mmap
  // threshold at the first large free, so later ones come from the heap, and one freed there
  // stays resident beside the next stage's arrays: remodel --mesh of 10^5 branches peaked
  // 70 MB higher (issue 19, docs/benchmarks.md). A fixed threshold keeps them mapped apart.
  mallopt(M_MMAP_THRESHOLD, 4 << 20);
#endif
  std::vector<char*> kept(argv, argv + argc);
  std::string threadsError;
  if (!TakeThreadsOption(kept, threadsError))
  {
    return Fail(threadsError);
  }
  kept.push_back(nullptr);
  argc = static_cast<int>(kept.size()) - 1;
  argv = kept.data();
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
  if (command == "export")
  {
    return Export(argc, argv);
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
