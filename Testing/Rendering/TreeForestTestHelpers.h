// SPDX-License-Identifier: BSD-3-Clause
// Shared set-up of the forest mapper tests (and the forest benchmark): source trees
// remodelled once, instances as shallow copies with the forest contract's field arrays
// (docs/forests.md) in a vtkPartitionedDataSetCollection.
#ifndef TreeForestTestHelpers_h
#define TreeForestTestHelpers_h

#include "vtkActor.h"
#include "vtkCommand.h"
#include "vtkCompositeDataSet.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkIntArray.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPolyData.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTesting.h"
#include "vtkTreeForestMapper.h"
#include "vtkTreeRemodeler.h"
#include "vtkXfrogReader.h"

#include "TreeArrayNames.h"
#include "TreeGenerator.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <string>
#include <vector>

namespace foresttest
{
/// The tests' checks: each failed one is printed; Ok is whether all passed.
struct Checks
{
  bool Ok = true;
  bool operator()(bool condition, const std::string& what)
  {
    if (!condition)
    {
      std::cerr << "FAILED: " << what << "\n";
      this->Ok = false;
    }
    return condition;
  }
};

/// Collects the error messages of the object it observes.
class ErrorCollector : public vtkCommand
{
public:
  static ErrorCollector* New() { return new ErrorCollector; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    ++this->Count;
    this->Text += std::string(" [") + static_cast<const char*>(data) + "]";
  }
  int Count = 0;
  std::string Text;
};

/// The bark's look in the forest tests (the CLI's colours).
inline void StyleBark(vtkActor* actor)
{
  actor->GetProperty()->SetColor(0.55, 0.40, 0.28);
  actor->GetProperty()->SetAmbient(0.15);
  actor->GetProperty()->SetDiffuse(0.85);
}

/// `window` of `width` x `height`, no multisampling, drawing `renderer` on white.
inline void SetUpWindow(vtkRenderWindow* window, vtkRenderer* renderer, int width, int height)
{
  renderer->SetBackground(1.0, 1.0, 1.0);
  window->SetSize(width, height);
  window->SetMultiSamples(0);
  window->AddRenderer(renderer);
}

/// A remodelled tree (vtkTreeRemodeler's output, the mappers' input).
inline vtkSmartPointer<vtkPolyData> Remodel(const std::string& objFile)
{
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(objFile.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort());
  remodeler->Update();
  auto tree = vtkSmartPointer<vtkPolyData>::New();
  tree->ShallowCopy(remodeler->GetOutput());
  return tree->GetNumberOfCells() > 0 ? tree : nullptr;
}

/// A remodelled tree and its leaves (vtkTreeRemodeler's ports 0 and 2); false where either
/// is empty.
inline bool RemodelWithLeaves(const std::string& objFile,
  vtkSmartPointer<vtkPolyData>& bark,
  vtkSmartPointer<vtkPolyData>& leaves)
{
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(objFile.c_str());
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort());
  remodeler->SetLeavesConnection(reader->GetOutputPort(1));
  remodeler->Update();
  bark = vtkSmartPointer<vtkPolyData>::New();
  bark->ShallowCopy(remodeler->GetOutput());
  leaves = vtkSmartPointer<vtkPolyData>::New();
  leaves->ShallowCopy(remodeler->GetLeavesOutput());
  return bark->GetNumberOfCells() > 0 && leaves->GetNumberOfCells() > 0;
}

/// The vtkTesting of a test's arguments (its data root and temporary directory).
inline vtkSmartPointer<vtkTesting> TestingOf(int argc, char* argv[])
{
  auto testing = vtkSmartPointer<vtkTesting>::New();
  for (int i = 0; i < argc; ++i)
  {
    testing->AddArgument(argv[i]);
  }
  return testing;
}

/// The data root's sample tree, remodelled; nullptr (said on stderr) where it did not go
/// through the pipeline.
inline vtkSmartPointer<vtkPolyData> SampleTree(int argc, char* argv[])
{
  auto tree = Remodel(std::string(TestingOf(argc, argv)->GetDataRoot()) + "/sample-tree.obj");
  if (!tree)
  {
    std::cerr << "the sample tree did not go through the pipeline\n";
  }
  return tree;
}

/// `forest` drawn the tests' way: by Mapper (no scalar colours) through Actor (the bark's
/// look unless `bark` is false) in Renderer, on a `width` x `height` Window (SetUpWindow).
struct ForestView
{
  vtkNew<vtkTreeForestMapper> Mapper;
  vtkNew<vtkActor> Actor;
  vtkNew<vtkRenderer> Renderer;
  vtkNew<vtkRenderWindow> Window;

  ForestView(vtkDataObject* forest, int width, int height, bool bark = true)
  {
    this->Mapper->SetInputDataObject(forest);
    this->Mapper->ScalarVisibilityOff();
    this->Actor->SetMapper(this->Mapper);
    if (bark)
    {
      StyleBark(this->Actor);
    }
    this->Renderer->AddActor(this->Actor);
    SetUpWindow(this->Window, this->Renderer, width, height);
  }
};

/// `count` source trees: the sample tree, then generated trees of seeds 2, 3, ...
/// (written to `tempDir`). Empty on failure.
inline std::vector<vtkSmartPointer<vtkPolyData>> SourceTrees(const std::string& sampleObj,
  const std::string& tempDir,
  int count)
{
  std::vector<vtkSmartPointer<vtkPolyData>> trees;
  if (auto sample = Remodel(sampleObj))
  {
    trees.push_back(sample);
  }
  for (int s = 1; s < count; ++s)
  {
    treeremodel::TreeGeneratorOptions options;
    options.Seed = static_cast<std::uint32_t>(1 + s);
    options.Levels = 3;
    options.ChildrenPerBranch = { 4, 3 };
    options.TrunkLength = 6.0 + s;
    options.TrunkWidth = 0.5;
    const std::string path = tempDir + "/forest-source-" + std::to_string(s) + ".obj";
    std::string error;
    if (!treeremodel::WriteXfrogObjFile(treeremodel::GenerateTree(options), options, path, error))
    {
      return {};
    }
    if (auto tree = Remodel(path))
    {
      trees.push_back(tree);
    }
  }
  if (static_cast<int>(trees.size()) != count)
  {
    trees.clear();
  }
  return trees;
}

/// Row-major model matrix: uniform `scale`, then `angle` radians about y (the trees'
/// up axis), then translation `t`.
inline std::array<double, 16> Placement(double scale, double angle, const double t[3])
{
  const double c = std::cos(angle), s = std::sin(angle);
  return { scale * c,
    0.0,
    scale * s,
    t[0],
    0.0,
    scale,
    0.0,
    t[1],
    -scale * s,
    0.0,
    scale * c,
    t[2],
    0.0,
    0.0,
    0.0,
    1.0 };
}

struct Instance
{
  int Source = 0;
  std::array<double, 16> Matrix;
  vtkSmartPointer<vtkDataArray> Poses; // nullptr: none
};

/// The forest of the contract: block i is instance i, a shallow copy of its source with
/// its own field data (ForestTreeId, TreeSourceId, TreeSource, TreePlacement, BonePose).
inline vtkSmartPointer<vtkPartitionedDataSetCollection> MakeForest(
  const std::vector<vtkSmartPointer<vtkPolyData>>& sources,
  const std::vector<Instance>& instances)
{
  auto forest = vtkSmartPointer<vtkPartitionedDataSetCollection>::New();
  forest->SetNumberOfPartitionedDataSets(static_cast<unsigned int>(instances.size()));
  for (std::size_t i = 0; i < instances.size(); ++i)
  {
    const Instance& in = instances[i];
    vtkPolyData* source = sources[static_cast<std::size_t>(in.Source)];
    vtkNew<vtkPolyData> tree;
    tree->ShallowCopy(source);
    vtkNew<vtkFieldData> fd;
    for (int a = 0; a < source->GetFieldData()->GetNumberOfArrays(); ++a)
    {
      fd->AddArray(source->GetFieldData()->GetAbstractArray(a));
    }
    auto idArray = [&fd](const char* name, vtkIdType value)
    {
      vtkNew<vtkIdTypeArray> a;
      a->SetName(name);
      a->InsertNextValue(value);
      fd->AddArray(a);
    };
    idArray(treeremodel::arrays::ForestTreeId, static_cast<vtkIdType>(i));
    idArray(treeremodel::arrays::TreeSourceId, in.Source);
    vtkNew<vtkStringArray> file;
    file->SetName(treeremodel::arrays::TreeSource);
    file->InsertNextValue("source-" + std::to_string(in.Source) + ".obj");
    fd->AddArray(file);
    vtkNew<vtkDoubleArray> placement;
    placement->SetName(treeremodel::arrays::TreePlacement);
    placement->SetNumberOfComponents(16);
    placement->InsertNextTuple(in.Matrix.data());
    fd->AddArray(placement);
    if (in.Poses)
    {
      fd->AddArray(in.Poses);
    }
    tree->SetFieldData(fd);
    vtkNew<vtkPartitionedDataSet> block;
    block->SetPartition(0, tree);
    forest->SetPartitionedDataSet(static_cast<unsigned int>(i), block);
    forest->GetMetaData(static_cast<unsigned int>(i))
      ->Set(vtkCompositeDataSet::NAME(), ("source-" + std::to_string(in.Source)).c_str());
  }
  vtkNew<vtkIntArray> up;
  up->SetName(treeremodel::arrays::ForestUpAxis);
  up->InsertNextValue(1);
  forest->GetFieldData()->AddArray(up);
  return forest;
}

/// Bone poses that move every bone of `tree` by `t` (rows of [I | t]).
inline vtkSmartPointer<vtkDataArray> TranslationPoses(vtkPolyData* tree, const double t[3])
{
  const vtkIdType bones =
    tree->GetFieldData()->GetArray(treeremodel::arrays::BoneStart)->GetNumberOfTuples();
  auto poses = vtkSmartPointer<vtkDoubleArray>::New();
  poses->SetName(treeremodel::arrays::BonePose);
  poses->SetNumberOfComponents(12);
  poses->SetNumberOfTuples(bones);
  const double row[12] = { 1, 0, 0, t[0], 0, 1, 0, t[1], 0, 0, 1, t[2] };
  for (vtkIdType b = 0; b < bones; ++b)
  {
    poses->SetTuple(b, row);
  }
  return poses;
}

/// Diagonal of a tree's bounds.
inline double Diagonal(vtkPolyData* tree)
{
  double b[6];
  tree->GetBounds(b);
  return std::sqrt(
    (b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
}

/// The test forest: 3 source trees, 9 instances on a 3 x 3 grid, each turned and scaled
/// (sizes relative to the sample tree), and the grid's centre and size.
struct NineTrees
{
  std::vector<vtkSmartPointer<vtkPolyData>> Sources;
  std::vector<Instance> Instances;
  vtkSmartPointer<vtkPartitionedDataSetCollection> Forest;
  double Centre[3] = { 0.0, 0.0, 0.0 };
  double Size = 1.0;             ///< the sample tree's diagonal
  double CameraDistance = 1.0;   ///< from Centre, for the CLI's camera (PlaceCamera)
  double TwigCullDistance = 1.0; ///< levels 2 and up: the far row loses its twigs
};

inline bool MakeNineTrees(NineTrees& scene,
  const std::string& sampleObj,
  const std::string& tempDir)
{
  scene.Sources = SourceTrees(sampleObj, tempDir, 3);
  if (scene.Sources.size() != 3)
  {
    return false;
  }
  const double d = Diagonal(scene.Sources[0]);
  scene.Size = d;
  for (int k = 0; k < 9; ++k)
  {
    Instance in;
    in.Source = (k + k / 3) % 3;
    double bounds[6];
    scene.Sources[static_cast<std::size_t>(in.Source)]->GetBounds(bounds);
    const double fit = d / Diagonal(scene.Sources[static_cast<std::size_t>(in.Source)]);
    const double scale = fit * (0.7 + 0.08 * k);
    const double t[3] = { 0.6 * d * (k % 3) - scale * 0.5 * (bounds[0] + bounds[1]),
      -scale * bounds[2],
      0.6 * d * (k / 3) - scale * 0.5 * (bounds[4] + bounds[5]) };
    in.Matrix = Placement(scale, 0.7 * k, t);
    scene.Instances.push_back(in);
  }
  scene.Forest = MakeForest(scene.Sources, scene.Instances);
  scene.Centre[0] = 0.6 * d;
  scene.Centre[1] = 0.35 * d;
  scene.Centre[2] = 0.6 * d;
  scene.CameraDistance = 3.0 * d;
  scene.TwigCullDistance = 3.3 * d;
  return true;
}

/// MakeNineTrees from a test's arguments: the data root's sample tree, generated trees in
/// its temporary directory; false (said on stderr) where a tree did not go through.
inline bool MakeNineTrees(NineTrees& scene, int argc, char* argv[])
{
  vtkSmartPointer<vtkTesting> testing = TestingOf(argc, argv);
  if (!MakeNineTrees(scene,
        std::string(testing->GetDataRoot()) + "/sample-tree.obj",
        testing->GetTempDirectory()))
  {
    std::cerr << "the source trees did not go through the pipeline\n";
    return false;
  }
  return true;
}

/// The RGB pixels of `window`'s last render (its back buffer), rows from the bottom.
inline std::vector<unsigned char> Capture(vtkRenderWindow* window)
{
  const int* size = window->GetSize();
  unsigned char* data = window->GetPixelData(0, 0, size[0] - 1, size[1] - 1, 0);
  std::vector<unsigned char> pixels(data, data + 3 * size[0] * size[1]);
  delete[] data;
  return pixels;
}

/// Fraction of pixels whose RGB differ by more than `tolerance` in some channel, between
/// two images of Capture.
inline double PixelDifference(const std::vector<unsigned char>& a,
  const std::vector<unsigned char>& b,
  int tolerance)
{
  if (a.size() != b.size() || a.empty())
  {
    return 1.0;
  }
  std::size_t differ = 0;
  for (std::size_t p = 0; p < a.size(); p += 3)
  {
    for (std::size_t c = 0; c < 3; ++c)
    {
      if (std::abs(static_cast<int>(a[p + c]) - static_cast<int>(b[p + c])) > tolerance)
      {
        ++differ;
        break;
      }
    }
  }
  return static_cast<double>(differ) / static_cast<double>(a.size() / 3);
}

/// Pixels that are not the white background.
inline std::size_t Covered(const std::vector<unsigned char>& a)
{
  std::size_t n = 0;
  for (std::size_t p = 0; p < a.size(); p += 3)
  {
    n += (a[p] < 250 || a[p + 1] < 250 || a[p + 2] < 250) ? 1 : 0;
  }
  return n;
}
} // namespace foresttest

#endif
