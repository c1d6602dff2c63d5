// SPDX-License-Identifier: BSD-3-Clause
// tree-viewer: the remodelled tree in the wind, interactively.
//
//   tree-viewer [FILE] [--size WxH] [--distance D] [--wind S] [--forest N | --forest FOREST
//               [--no-split-trees]]
//               [--frames N [--offscreen] [--keys K1,K2,...] [--image OUT.png] [--json]]
//
// FILE is an Xfrog .obj or a QSM .csv/.txt (remodelled on start) or a .vtp from `tree-remodel
// remodel
// --mesh`; default: the bundled sample tree. The leaves (an .obj's, or --leaves L.vtp from
// `remodel --leaves`) are drawn posed by the same wind; --no-leaves leaves them out. A repeating
// timer advances vtkWindAnimator's time with the wall clock and redraws. Keys:
//   Up / w, Down / s   wind strength +/- 0.25
//   + (=), -           maximum tessellation level +/- 1
//   t                  tessellation on / off (off: the base mesh, posed on the CPU)
//   l                  leaves on / off
//   q / e              quit; the mouse moves the camera as usual
// --frames N runs N timer steps and exits (0), printing the measured frames/s; each
// --keys entry (a key name as above: Up, Down, w, s, plus, minus, t) is pressed at one
// step, in order, through the interactor. --offscreen does the N steps without a
// window or an interactor. --forest N plants N x N copies of the tree on a grid, each
// turned and sized differently and swaying with its own gusts (its own animator seed
// and mapper), so the level of detail and the culling differ from tree to tree.
// --forest FOREST (an existing path: a placement table, a directory or a list of tree
// files, as vtkTreeForestReader takes them; a number is always N, so a forest file named
// like one is given with a separator or an extension, ./3) draws that forest instead of FILE:
// vtkTreeForestReader -> vtkTreeRemodeler -> vtkWindAnimator (the time of each frame) ->
// vtkTreeForestMapper, the camera framing the whole forest; the trees' leaves (an .obj's;
// --no-leaves leaves them out) are drawn by the same mapper, posed by the bark's poses,
// fluttering at the wind's strength and thinned with distance as the CLI's are (l toggles
// them), and t switches to the unposed base meshes. Failed trees are listed; a forest where no
// tree loaded is an error. "Nd" distances are then diagonals of its first tree. A file of
// several trees there (a QSM plot, an OBJ of several trunks) is one tree per trunk, or with
// --no-split-trees one tree (the reader's SplitTrees).
// --image writes the last frame as PNG. The mapper options of `tree-remodel render`
// (--max-level, --max-distance, --start-distance, --cull LEVEL=D, --no-cull, --no-tessellation,
// --displacement) apply to every tree's mapper, on top of the mapper's own defaults.

#include "vtkActor.h"
#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkInteractorStyleTrackballCamera.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderWindowInteractor.h"
#include "vtkRenderer.h"
#include "vtkSkinDeformer.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTextActor.h"
#include "vtkTextProperty.h"
#include "vtkTreeForestMapper.h"
#include "vtkTreeForestReader.h"
#include "vtkTreeRemodeler.h"
#include "vtkTreeTessellationMapper.h"
#include "vtkWindAnimator.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXfrogReader.h"

#include "TreeArrayNames.h"
#include "TreeDataValidation.h"
#include "TreeFaceBones.h"
#include "TreeFileReader.h"
#include "TreeLeafActor.h"
#include "TreeMapperOptions.h"
#include "TreeRenderTiming.h"
#include "TreeWindowImage.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace
{
using Clock = std::chrono::steady_clock;

constexpr const char* Usage =
  "usage: tree-viewer [FILE] [--size WxH] [--distance D] [--wind S | --still] [--forest N | "
  "--forest FOREST [--no-split-trees]]\n"
  "                   [--frames N [--offscreen] [--keys K1,K2,...] [--image OUT.png] [--json]]\n"
  "                   [--leaves L.vtp | --no-leaves] [--max-level N] [--max-distance D]\n"
  "                   [--start-distance D] [--cull LEVEL=D ...] [--no-cull] [--no-tessellation]\n"
  "                   [--displacement S] [--leaf-thinning D | --no-leaf-thinning]\n"
  "                   (D: world units or Nd bounding diagonals)\n"
  "  --still: the clock stays at 0 (the tree at rest, drawn as the animated one is)\n"
  "  --forest N: an N x N grid of the tree (1-20), even where a file N exists;\n"
  "  --forest FOREST: a placement table, directory or list (a number-like name as ./N);\n"
  "      --no-split-trees: its files of several trees stay one tree each (TreeId)\n"
  "  keys: Up/w Down/s wind, +/- maximum tessellation level, t tessellation, l leaves, q quit\n";

/// Whether the viewer uses `key` (a VTK key symbol).
bool KnownKey(const std::string& key)
{
  for (const char* k :
    { "Up", "w", "Down", "s", "plus", "equal", "KP_Add", "minus", "KP_Subtract", "t", "l" })
  {
    if (key == k)
    {
      return true;
    }
  }
  return false;
}

/// One tree of the scene: its own animator (seed), CPU deformer and mappers.
struct Tree
{
  vtkNew<vtkWindAnimator> Animator;
  vtkNew<vtkSkinDeformer> Deformer; // the posed base mesh, while tessellation is off
  vtkNew<vtkTreeTessellationMapper> Mapper;
  vtkNew<vtkPolyDataMapper> BaseMapper;
  vtkNew<vtkActor> Actor;
  treerender::LeafLayer Leaves; // posed by the bark's animator
};

/// A forest file's pipeline, drawn by one forest mapper (instanced).
struct Forest
{
  vtkNew<vtkTreeForestReader> Reader;
  vtkNew<vtkTreeRemodeler> Remodeler;
  vtkNew<vtkWindAnimator> Animator;
  vtkNew<vtkTreeForestMapper> Mapper;
  vtkNew<vtkActor> Actor;
  long long Instances = 0;     // trees that loaded
  long long BaseTriangles = 0; // of all of them
  vtkIdType PoseUploads = 0;   // the mapper's, before the last frame
};

/// The viewer's scene and state; Step() is one timer tick.
struct Viewer
{
  std::vector<std::unique_ptr<Tree>> Trees;
  std::unique_ptr<Forest> Stand; // --forest FOREST: drawn instead of Trees
  vtkNew<vtkRenderer> Renderer;
  vtkNew<vtkRenderWindow> Window;
  vtkNew<vtkTextActor> Text;
  vtkPolyData* Mesh = nullptr;
  vtkPolyData* LeafData = nullptr;         // null: no leaves
  vtkSmartPointer<vtkTexture> LeafTexture; // the OBJ's leaf material; null: the built-in leaf
  bool ShowLeaves = true;
  long long BaseTriangles = 0; // of one tree
  double Wind = 1.0;
  bool Still = false; // the clock stays at 0: nothing re-executes after the first frame
  bool Tessellation = true;
  Clock::time_point Start = Clock::now(), LastStep, OverlayTime;
  bool OverlayStale = false; // a key changed what the overlay shows
  double SmoothedFps = 0.0;
  int Steps = 0, PosedSteps = 0;
  std::set<double> Times;

  vtkTreeTessellationMapper* FirstMapper() const { return this->Trees.front()->Mapper; }
  double MaxLevel() const
  {
    return this->Stand ? this->Stand->Mapper->GetMaxTessellationLevel()
                       : this->FirstMapper()->GetMaxTessellationLevel();
  }
  /// Trees in the scene, and base-mesh triangles of all of them.
  long long TreeCount() const
  {
    return this->Stand ? this->Stand->Instances : static_cast<long long>(this->Trees.size());
  }
  long long AllBaseTriangles() const
  {
    return this->Stand ? this->Stand->BaseTriangles
                       : this->BaseTriangles * static_cast<long long>(this->Trees.size());
  }

  /// The forest of `stand` (its pipeline updated), framed whole.
  void BuildForest(std::unique_ptr<Forest> stand,
    int width,
    int height,
    double distance,
    bool offscreen)
  {
    this->Stand = std::move(stand);
    Forest& f = *this->Stand;
    f.Animator->SetWindStrength(this->Wind);
    f.Mapper->ScalarVisibilityOff();
    f.Actor->SetMapper(f.Mapper);
    vtkProperty* p = f.Actor->GetProperty();
    p->SetColor(0.55, 0.40, 0.28);
    p->SetAmbient(0.15);
    p->SetDiffuse(0.85);
    p->SetSpecular(0.1);
    this->Renderer->AddActor(f.Actor);
    this->SetUpWindow(width, height, offscreen);
    double bounds[6];
    f.Mapper->GetBounds(bounds);
    const double centre[3] = {
      0.5 * (bounds[0] + bounds[1]), 0.5 * (bounds[2] + bounds[3]), 0.5 * (bounds[4] + bounds[5])
    };
    const double diagonal = std::sqrt(std::pow(bounds[1] - bounds[0], 2) +
      std::pow(bounds[3] - bounds[2], 2) + std::pow(bounds[5] - bounds[4], 2));
    auto* forest =
      vtkPartitionedDataSetCollection::SafeDownCast(f.Remodeler->GetOutputDataObject(0));
    vtkDataArray* upAxis =
      forest ? forest->GetFieldData()->GetArray(treeremodel::arrays::ForestUpAxis) : nullptr;
    const int up = upAxis && upAxis->GetNumberOfTuples() > 0
      ? std::clamp(static_cast<int>(upAxis->GetTuple1(0)), 0, 2)
      : 1;
    treerender::PlaceCamera(this->Renderer, centre, distance > 0.0 ? distance : 1.2 * diagonal, up);
  }

  void SetUpWindow(int width, int height, bool offscreen)
  {
    this->Renderer->SetBackground(1.0, 1.0, 1.0);
    this->Text->GetTextProperty()->SetFontSize(14);
    this->Text->GetTextProperty()->SetColor(0.1, 0.1, 0.1);
    this->Text->SetDisplayPosition(10, 10);
    this->Renderer->AddActor2D(this->Text);
    this->Window->SetSize(width, height);
    this->Window->SetMultiSamples(0);
    this->Window->SetOffScreenRendering(offscreen ? 1 : 0);
    this->Window->SetWindowName("TreeRemodel viewer");
    this->Window->AddRenderer(this->Renderer);
  }

  /// `forest` x `forest` trees (1: the tree alone, as it is).
  void Build(vtkPolyData* mesh, int width, int height, double distance, int forest, bool offscreen)
  {
    this->Mesh = mesh;
    this->BaseTriangles = treerender::TriangleCount(mesh);
    double centre[3], bounds[6];
    const double diagonal = treerender::CentreAndDiagonal(mesh, centre);
    mesh->GetBounds(bounds);
    // The trunk's axis is up (Y-up Xfrog files, Z-up scans alike); trees stand on its minimum.
    const int up = treerender::TreeUpAxis(mesh);
    const int across[2] = { (up + 1) % 3, (up + 2) % 3 };
    const double spacing = 0.9 *
      std::max({ bounds[2 * across[0] + 1] - bounds[2 * across[0]],
        bounds[2 * across[1] + 1] - bounds[2 * across[1]],
        1e-6 * diagonal });
    double base[3] = { centre[0], centre[1], centre[2] };
    base[up] = bounds[2 * up];
    for (int i = 0; i < forest * forest; ++i)
    {
      auto tree = std::make_unique<Tree>();
      tree->Animator->SetInputData(mesh);
      tree->Animator->SetWindStrength(this->Wind);
      tree->Animator->SetSeed(2011u + static_cast<unsigned int>(i));
      tree->Mapper->SetInputConnection(tree->Animator->GetOutputPort());
      tree->Mapper->ScalarVisibilityOff();
      tree->Deformer->SetInputConnection(tree->Animator->GetOutputPort());
      tree->BaseMapper->SetInputConnection(tree->Deformer->GetOutputPort());
      tree->BaseMapper->ScalarVisibilityOff();
      vtkActor* actor = tree->Actor;
      actor->SetMapper(tree->Mapper);
      vtkProperty* p = actor->GetProperty();
      p->SetColor(0.55, 0.40, 0.28); // bark brown, as the CLI draws it
      p->SetAmbient(0.15);
      p->SetDiffuse(0.85);
      p->SetSpecular(0.1);
      if (forest > 1)
      {
        // Grid position, a golden-angle turn and a size from 0.8 to 1.2 (deterministic).
        double offset[3] = { 0.0, 0.0, 0.0 };
        offset[across[0]] = spacing * ((i % forest) - 0.5 * (forest - 1));
        offset[across[1]] = spacing * ((i / forest) - 0.5 * (forest - 1));
        double axis[3] = { 0.0, 0.0, 0.0 };
        axis[up] = 1.0;
        actor->SetOrigin(base);
        actor->SetPosition(offset);
        actor->RotateWXYZ(std::fmod(137.508 * i, 360.0), axis[0], axis[1], axis[2]);
        const double size = 0.8 + 0.4 * std::fmod(0.618034 * i, 1.0);
        actor->SetScale(size);
      }
      this->Renderer->AddActor(actor);
      if (this->LeafData)
      {
        tree->Leaves.Setup(this->LeafData, true, this->Wind, true, this->LeafTexture);
        tree->Leaves.Wind->SetSeed(tree->Animator->GetSeed());
        tree->Leaves.Flutter->SetSeed(tree->Animator->GetSeed());
        vtkActor* leaves = tree->Leaves.Actor;
        leaves->SetOrigin(actor->GetOrigin());
        leaves->SetPosition(actor->GetPosition());
        leaves->SetOrientation(actor->GetOrientation());
        leaves->SetScale(actor->GetScale());
        this->Renderer->AddActor(leaves);
      }
      this->Trees.push_back(std::move(tree));
    }
    this->SetUpWindow(width, height, offscreen);
    // A forest is seen whole: its diagonal grows with the grid.
    const double extent =
      std::sqrt(diagonal * diagonal + 2.0 * std::pow(spacing * (forest - 1), 2));
    treerender::PlaceCamera(this->Renderer, centre, distance > 0.0 ? distance : 1.5 * extent, up);
  }

  /// Applies one key (a VTK key symbol); false when the viewer does not use it.
  bool Key(const std::string& key)
  {
    if (!KnownKey(key))
    {
      return false;
    }
    double level = this->MaxLevel();
    if (key == "Up" || key == "w")
    {
      this->Wind = std::min(100.0, this->Wind + 0.25);
    }
    else if (key == "Down" || key == "s")
    {
      this->Wind = std::max(0.0, this->Wind - 0.25);
    }
    else if (key == "plus" || key == "equal" || key == "KP_Add")
    {
      level += 1.0;
    }
    else if (key == "minus" || key == "KP_Subtract")
    {
      level -= 1.0;
    }
    else if (key == "t")
    {
      // The standard path draws the rest pose, so off means the CPU-posed base mesh.
      this->Tessellation = !this->Tessellation;
    }
    else if (key == "l")
    {
      this->ShowLeaves = !this->ShowLeaves;
    }
    this->OverlayStale = true;
    if (this->Stand)
    {
      // the forest mapper's standard path draws the base meshes unposed
      this->Stand->Mapper->SetMaxTessellationLevel(level);
      this->Stand->Mapper->SetTessellation(this->Tessellation);
      this->Stand->Animator->SetWindStrength(this->Wind);
      this->Stand->Mapper->SetLeafFlutterStrength(this->Wind);
      this->Stand->Mapper->SetDrawLeaves(this->ShowLeaves);
    }
    for (const auto& tree : this->Trees)
    {
      tree->Leaves.SetShown(this->ShowLeaves && this->LeafData);
      tree->Leaves.Wind->SetWindStrength(this->Wind);
      tree->Leaves.Flutter->SetWindStrength(this->Wind);
      tree->Mapper->SetMaxTessellationLevel(level);
      tree->Actor->SetMapper(this->Tessellation ? static_cast<vtkMapper*>(tree->Mapper)
                                                : static_cast<vtkMapper*>(tree->BaseMapper));
      tree->Animator->SetWindStrength(this->Wind);
      // Leaves go with culled twigs only while the bark is tessellated (and culled).
      if (vtkTreeLeafMapper* leaves = tree->Leaves.LeafMapper())
      {
        this->Tessellation ? leaves->CopyLevelCullDistances(tree->Mapper)
                           : leaves->RemoveAllLevelCullDistances();
      }
    }
    return true;
  }

  /// One frame: the animator at the wall-clock time, the overlay, a render.
  void Step()
  {
    const Clock::time_point now = Clock::now();
    const double time =
      this->Still ? 0.0 : std::chrono::duration<double>(now - this->Start).count();
    if (this->Steps > 0)
    {
      const double dt = std::chrono::duration<double>(now - this->LastStep).count();
      const double fps = dt > 0.0 ? 1.0 / dt : 0.0;
      this->SmoothedFps = this->Steps == 1 ? fps : 0.9 * this->SmoothedFps + 0.1 * fps;
    }
    this->LastStep = now;
    // Through the pipeline, as ParaView's animation would: the mapper's next update
    // keeps this request and re-executes the animator only.
    std::vector<vtkMTimeType> deformed;
    if (this->Stand)
    {
      this->Stand->PoseUploads = this->Stand->Mapper->GetNumberOfPoseUploads();
      this->Stand->Animator->UpdateTimeStep(time);
    }
    for (const auto& tree : this->Trees)
    {
      vtkAlgorithm* last = this->Tessellation ? static_cast<vtkAlgorithm*>(tree->Animator)
                                              : static_cast<vtkAlgorithm*>(tree->Deformer);
      deformed.push_back(tree->Deformer->GetOutput()->GetMTime());
      // Only the levels this frame's camera can draw are posed; the CPU deformer draws all.
      tree->Animator->SetMaximumPosedLevel(
        this->Tessellation ? tree->Mapper->GetDeepestDrawnLevel(this->Renderer, tree->Actor) : -1);
      last->UpdateTimeStep(time);
      if (this->LeafData && this->ShowLeaves)
      {
        // The bark's poses, and nothing at all while every leaf is culled.
        tree->Leaves.SetTime(time, tree->Animator->GetOutput(), this->Renderer);
      }
    }
    // New overlay text twice a second, and after a key: laying text out costs as much as
    // drawing a far tree, and the counts in it change with every pose.
    if (this->Steps == 0 || this->OverlayStale ||
      now - this->OverlayTime > std::chrono::milliseconds(500))
    {
      this->OverlayTime = now;
      this->OverlayStale = false;
      std::ostringstream text;
      text.setf(std::ios::fixed);
      text.precision(1);
      text << "fps " << this->SmoothedFps << "   wind " << std::setprecision(2) << this->Wind
           << "   max level " << std::setprecision(0) << this->MaxLevel() << "   tessellation "
           << (this->Tessellation ? "on" : "off") << "   " << this->Primitives() << " primitives   "
           << this->LeavesDrawn() << " leaves\n"
           << "Up/Down wind, +/- level, t tessellation, l leaves, q quit";
      this->Text->SetInput(text.str().c_str());
    }
    this->Renderer->ResetCameraClippingRange(); // posed twigs may leave the rest bounds
    this->Window->Render();
    // every tree: the forest's poses went to the GPU this frame
    bool posed = !this->Stand ||
      (this->Tessellation && this->Stand->Mapper->GetLastDrawTessellated() &&
        this->Stand->Mapper->GetNumberOfPoseUploads() > this->Stand->PoseUploads);
    for (std::size_t i = 0; i < this->Trees.size(); ++i)
    {
      const Tree& tree = *this->Trees[i];
      posed = posed &&
        (this->Tessellation ? tree.Mapper->GetLastDrawPosed()
                            : tree.Deformer->GetOutput()->GetMTime() > deformed[i]);
    }
    this->PosedSteps += posed ? 1 : 0;
    this->Times.insert(this->Stand ? this->Stand->Animator->GetLastTime()
                                   : this->Trees.front()->Animator->GetLastTime());
    ++this->Steps;
  }

  /// Leaves drawn in a frame, all trees.
  long long LeavesDrawn() const
  {
    // The leaf mappers' own counts: after culling and thinning, 0 while hidden.
    if (this->Stand)
    {
      return this->ShowLeaves ? static_cast<long long>(this->Stand->Mapper->GetLastLeavesDrawn())
                              : 0;
    }
    long long sum = 0;
    for (const auto& tree : this->Trees)
    {
      sum += this->ShowLeaves && this->LeafData ? tree->Leaves.LeavesDrawn() : 0;
    }
    return sum;
  }

  /// Triangles of the last frame, all trees: the GPU's counts, or the base meshes'.
  long long Primitives() const
  {
    if (this->Stand)
    {
      // its standard path counts the base triangles it draws
      return std::max<long long>(
        0, static_cast<long long>(this->Stand->Mapper->GetLastPrimitivesGenerated()));
    }
    long long sum = 0;
    for (const auto& tree : this->Trees)
    {
      sum += this->Tessellation
        ? std::max<long long>(0, static_cast<long long>(tree->Mapper->GetLastPrimitivesGenerated()))
        : this->BaseTriangles;
    }
    return sum;
  }
};

/// Keys of the trackball style, except those the viewer uses (the style's own w, s
/// and t switch to wireframe, surface and trackball mode).
class ViewerStyle : public vtkInteractorStyleTrackballCamera
{
public:
  static ViewerStyle* New();
  vtkTypeMacro(ViewerStyle, vtkInteractorStyleTrackballCamera);
  Viewer* Owner = nullptr;

  void OnKeyPress() override
  {
    if (!this->Owner || !this->Owner->Key(this->Interactor->GetKeySym()))
    {
      this->Superclass::OnKeyPress();
    }
  }
  void OnChar() override
  {
    switch (this->Interactor->GetKeyCode())
    {
      case 'w':
      case 's':
      case 't':
      case '+':
      case '=':
      case '-':
      case 'l':
        return; // handled in OnKeyPress
      case 'q':
      case 'e':
        // Not the style's TerminateApp: VTK 9.1's X event loop crashes in XPending
        // after it. Done ends the loop at the next event (the timer's, at the latest).
        this->Interactor->SetDone(true);
        return;
      default:
        this->Superclass::OnChar();
    }
  }
};
vtkStandardNewMacro(ViewerStyle);

/// Collects error messages of the pipeline, to report them once.
void CollectError(vtkObject*, unsigned long, void* clientData, void* callData)
{
  if (!callData)
  {
    return;
  }
  // VTK messages read "ERROR: In file, line N\nclass (0x...): text": keep the text. The
  // executive's "returned failure for request" repeats it in pipeline jargon.
  std::string text = static_cast<const char*>(callData);
  if (text.find("returned failure for request") != std::string::npos)
  {
    return;
  }
  const auto banner = text.find("): ");
  if (banner != std::string::npos)
  {
    text = text.substr(banner + 3);
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
  {
    text.pop_back();
  }
  static_cast<std::vector<std::string>*>(clientData)->push_back(text);
}

vtkSmartPointer<vtkPolyData> LoadMesh(const std::string& file,
  std::vector<std::string>& errors,
  vtkSmartPointer<vtkPolyData>* leaves = nullptr)
{
  vtkNew<vtkCallbackCommand> onError;
  onError->SetCallback(CollectError);
  onError->SetClientData(&errors);
  vtkSmartPointer<vtkPolyData> mesh;
  std::string error;
  if (!treefiles::CheckInputFile(file, error))
  {
    errors.push_back(error);
    return nullptr;
  }
  if (EndsWithNoCase(file, ".vtp"))
  {
    if (!CheckVtpStructure(file, error))
    {
      errors.push_back(error);
      return nullptr;
    }
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->AddObserver(vtkCommand::ErrorEvent, onError);
    reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, onError);
    reader->SetFileName(file.c_str());
    reader->Update();
    mesh = reader->GetOutput();
  }
  else
  {
    vtkSmartPointer<vtkAlgorithm> reader = NewTreeFileReader(file);
    vtkNew<vtkTreeRemodeler> remodeler;
    for (vtkAlgorithm* a :
      std::vector<vtkAlgorithm*>{ reader.GetPointer(), remodeler.GetPointer() })
    {
      a->AddObserver(vtkCommand::ErrorEvent, onError);
      a->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, onError);
    }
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
  if (!errors.empty() || !mesh || mesh->GetNumberOfCells() == 0 ||
    !treeremodel::IsRemodelledMesh(mesh))
  {
    if (errors.empty())
    {
      errors.push_back(file + " is not a remodelled tree (no cell FaceArea and point BoneIds)");
    }
    return nullptr;
  }
  // A saved tree is hostile input: checked before anything follows an index in it.
  if (!treeremodel::ValidateRemodelledTree(mesh, treeremodel::AllTreeParts, error))
  {
    errors.push_back(file + ": not a valid remodelled tree: " + error);
    return nullptr;
  }
  return mesh;
}

/// The forest reader's warnings, but for its "Tree failed" ones: the viewer lists the failed
/// trees itself (FailedTrees), once.
void ForwardWarning(vtkObject*, unsigned long, void*, void* callData)
{
  const char* text = static_cast<const char*>(callData);
  if (text && !std::strstr(text, "Tree failed: "))
  {
    vtkOutputWindowDisplayWarningText(text);
  }
}

/// Reads and remodels the forest at `path` into `stand`'s pipeline (errors of its filters
/// go to `errors`, now and on later frames); false where no tree loaded.
bool LoadForest(const std::string& path,
  Forest& stand,
  bool leaves,
  std::vector<std::string>& errors,
  std::vector<std::string>& failed)
{
  vtkNew<vtkCallbackCommand> onError;
  onError->SetCallback(CollectError);
  onError->SetClientData(&errors);
  for (vtkAlgorithm* a : std::vector<vtkAlgorithm*>{
         stand.Reader.GetPointer(), stand.Remodeler.GetPointer(), stand.Animator.GetPointer() })
  {
    a->AddObserver(vtkCommand::ErrorEvent, onError);
    a->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, onError);
  }
  vtkNew<vtkCallbackCommand> onWarning;
  onWarning->SetCallback(ForwardWarning);
  stand.Reader->AddObserver(vtkCommand::WarningEvent, onWarning);
  stand.Reader->SetFileName(path.c_str());
  stand.Remodeler->SetInputConnection(stand.Reader->GetOutputPort(0));
  stand.Animator->SetInputConnection(stand.Remodeler->GetOutputPort(0));
  stand.Mapper->SetInputConnection(stand.Animator->GetOutputPort());
  if (leaves)
  {
    // the reader's leaves, hung by the remodeler; posed by the bark's poses in the mapper
    stand.Remodeler->SetLeavesConnection(stand.Reader->GetOutputPort(1));
    stand.Mapper->SetLeavesConnection(stand.Remodeler->GetOutputPort(2));
  }
  stand.Remodeler->Update();
  auto* forest =
    vtkPartitionedDataSetCollection::SafeDownCast(stand.Remodeler->GetOutputDataObject(0));
  auto* failures = forest ? vtkStringArray::SafeDownCast(forest->GetFieldData()->GetAbstractArray(
                              treeremodel::arrays::FailedTrees))
                          : nullptr;
  for (vtkIdType i = 0; failures && i < failures->GetNumberOfValues(); ++i)
  {
    failed.push_back(failures->GetValue(i));
  }
  for (unsigned int b = 0; forest && b < forest->GetNumberOfPartitionedDataSets(); ++b)
  {
    vtkPartitionedDataSet* block = forest->GetPartitionedDataSet(b);
    auto* tree = block && block->GetNumberOfPartitions() > 0
      ? vtkPolyData::SafeDownCast(block->GetPartition(0))
      : nullptr;
    if (tree && tree->GetNumberOfCells() > 0)
    {
      ++stand.Instances;
      stand.BaseTriangles += treerender::TriangleCount(tree);
    }
  }
  if (stand.Instances == 0 && errors.empty())
  {
    errors.push_back("no tree of the forest loaded" +
      (failed.empty() ? std::string() : " (" + std::to_string(failed.size()) + " failed)"));
  }
  return errors.empty() && stand.Instances > 0;
}

/// The first tree of the remodelled forest (for "Nd" distances).
vtkPolyData* FirstForestTree(Forest& stand)
{
  auto* forest =
    vtkPartitionedDataSetCollection::SafeDownCast(stand.Remodeler->GetOutputDataObject(0));
  for (unsigned int b = 0; forest && b < forest->GetNumberOfPartitionedDataSets(); ++b)
  {
    vtkPartitionedDataSet* block = forest->GetPartitionedDataSet(b);
    auto* tree = block && block->GetNumberOfPartitions() > 0
      ? vtkPolyData::SafeDownCast(block->GetPartition(0))
      : nullptr;
    if (tree && tree->GetNumberOfCells() > 0)
    {
      return tree;
    }
  }
  return nullptr;
}

bool ParseNumber(const std::string& text, double& value)
{
  std::istringstream in(text);
  in >> value;
  return in && in.peek() == std::char_traits<char>::eof() && std::isfinite(value);
}

int Fail(const std::string& message)
{
  std::cerr << "tree-viewer: error: " << message << "\n";
  return 1;
}
} // namespace

int main(int argc, char* argv[])
{
  std::string file = TREEVIEWER_SAMPLE_TREE;
  int width = 800, height = 900, frames = 0;
  double distance = 0.0, wind = 1.0;
  int forest = 1;
  std::string forestFile; // --forest FOREST
  std::string image;
  bool offscreen = false, json = false, noLeaves = false, still = false, split = true;
  std::string leavesFile;
  std::map<std::string, std::string> mapperOptions; // the CLI's, on the mapper's defaults
  std::vector<std::string> keys;
  for (int i = 1; i < argc; ++i)
  {
    const std::string arg = argv[i];
    const bool hasValue = i + 1 < argc;
    double value = 0.0;
    if (arg == "--help" || arg == "-h")
    {
      std::cout << Usage;
      return 0;
    }
    if (arg == "--offscreen")
    {
      offscreen = true;
    }
    else if (arg == "--json")
    {
      json = true;
    }
    else if (arg == "--no-leaves")
    {
      noLeaves = true;
    }
    else if (arg == "--still")
    {
      still = true;
    }
    else if (arg == "--no-split-trees")
    {
      split = false; // a forest's file of several trees stays one (told apart by TreeId)
    }
    else if (arg == "--leaves" && hasValue)
    {
      leavesFile = argv[++i];
    }
    else if (std::find(treerender::MapperOptions.begin(), treerender::MapperOptions.end(), arg) !=
        treerender::MapperOptions.end() &&
      hasValue)
    {
      const std::string value = argv[++i];
      mapperOptions[arg] =
        arg == "--cull" && mapperOptions.count(arg) ? mapperOptions[arg] + "," + value : value;
    }
    else if (std::find(treerender::MapperFlags.begin(), treerender::MapperFlags.end(), arg) !=
      treerender::MapperFlags.end())
    {
      mapperOptions[arg] = "";
    }
    else if (arg == "--frames" && hasValue)
    {
      if (!ParseNumber(argv[++i], value) || value < 1 || value > 1e6 || value != std::floor(value))
      {
        return Fail("--frames needs a positive whole number");
      }
      frames = static_cast<int>(value);
    }
    else if (arg == "--size" && hasValue)
    {
      if (std::sscanf(argv[++i], "%dx%d", &width, &height) != 2 || width < 1 || height < 1 ||
        width > 8192 || height > 8192)
      {
        return Fail("--size needs WIDTHxHEIGHT");
      }
    }
    else if (arg == "--distance" && hasValue)
    {
      if (!ParseNumber(argv[++i], distance) || distance <= 0.0)
      {
        return Fail("--distance needs a positive number");
      }
    }
    else if (arg == "--wind" && hasValue)
    {
      if (!ParseNumber(argv[++i], wind) || wind < 0.0 || wind > 100.0)
      {
        return Fail("--wind needs a strength from 0 to 100");
      }
    }
    else if (arg == "--image" && hasValue)
    {
      image = argv[++i];
    }
    else if (arg == "--forest" && hasValue)
    {
      // A number is the grid's trees per row, even where a file of that name exists: such a
      // forest is named with a path separator or an extension (./3, 3.csv).
      const std::string given = argv[++i];
      std::error_code ec;
      const bool exists = std::filesystem::exists(given, ec);
      const bool pathLike =
        given.find('/') != std::string::npos || std::filesystem::path(given).has_extension();
      double value = 0.0;
      if (exists && pathLike)
      {
        forestFile = given;
      }
      else if (ParseNumber(given, value))
      {
        if (value < 1 || value > 20 || value != std::floor(value))
        {
          return Fail("--forest " + given +
            ": the grid takes a whole number from 1 to 20 (trees per row); a forest file of " +
            "that name is given as ./" + given);
        }
        forest = static_cast<int>(value);
      }
      else if (exists)
      {
        forestFile = given;
      }
      else
      {
        return Fail("--forest " + given +
          ": no such forest file or directory, and not a whole number from 1 to 20 (trees per " +
          "row)");
      }
    }
    else if (arg == "--keys" && hasValue)
    {
      std::istringstream list(argv[++i]);
      for (std::string key; std::getline(list, key, ',');)
      {
        keys.push_back(key);
      }
    }
    else if (arg.rfind("--", 0) == 0)
    {
      std::cerr << Usage;
      return Fail("unknown option or missing value: " + arg);
    }
    else
    {
      file = arg;
    }
  }
  if (offscreen && frames == 0)
  {
    return Fail("--offscreen needs --frames N (there is nobody to close the window)");
  }
  if (!image.empty() && frames == 0)
  {
    return Fail("--image needs --frames N (it writes the last frame)");
  }
  if (!keys.empty() && keys.size() >= static_cast<std::size_t>(frames))
  {
    return Fail("--keys needs --frames N with more frames than keys (one after each)");
  }

  std::vector<std::string> errors;
  bool forestLeaves = false;
  if (!forestFile.empty())
  {
    file = forestFile;
    forestLeaves = !noLeaves;
    noLeaves = true; // the forest mapper draws the forest's own leaves, not a tree's
    leavesFile.clear();
  }
  auto stand = forestFile.empty() ? nullptr : std::make_unique<Forest>();
  if (stand)
  {
    stand->Reader->SetSplitTrees(split);
  }
  std::vector<std::string> failedTrees;
  if (stand && !LoadForest(forestFile, *stand, forestLeaves, errors, failedTrees))
  {
    for (const auto& f : failedTrees)
    {
      std::cerr << "tree-viewer: failed: " << f << "\n";
    }
    for (const auto& e : errors)
    {
      std::cerr << "tree-viewer: error: " << forestFile << ": " << e << "\n";
    }
    return 1;
  }
  for (const auto& f : failedTrees)
  {
    std::cerr << "tree-viewer: warning: " << forestFile << ": tree failed, skipped: " << f << "\n";
  }
  vtkSmartPointer<vtkPolyData> leaves;
  vtkSmartPointer<vtkPolyData> mesh = stand ? vtkSmartPointer<vtkPolyData>(FirstForestTree(*stand))
                                            : LoadMesh(file, errors, noLeaves ? nullptr : &leaves);
  if (!mesh)
  {
    for (const auto& e : errors)
    {
      // Each error starts with the file it is about.
      std::cerr << "tree-viewer: error: " << (e.find(file) == std::string::npos ? file + ": " : "")
                << e << "\n";
    }
    return 1;
  }

  if (!noLeaves && !leavesFile.empty())
  {
    std::string error;
    if (!treefiles::CheckInputFile(leavesFile, error) || !CheckVtpStructure(leavesFile, error))
    {
      return Fail(error);
    }
    vtkNew<vtkXMLPolyDataReader> reader;
    reader->SetFileName(leavesFile.c_str());
    reader->Update();
    leaves = reader->GetOutput();
  }
  if (leaves && leaves->GetNumberOfCells() > 0)
  {
    std::string why;
    if (!treerender::LeavesArePoseable(leaves, why))
    {
      std::cerr << "tree-viewer: error: " << (leavesFile.empty() ? file : leavesFile)
                << ": leaves refused: " << why << "; drawing the bark only\n";
      leaves = nullptr;
    }
  }
  else
  {
    leaves = nullptr;
  }

  Viewer viewer;
  viewer.Wind = wind;
  viewer.Still = still;
  viewer.LeafData = leaves;
  std::string leafTexture;
  if (leaves && EndsWithNoCase(file, ".obj"))
  {
    viewer.LeafTexture = treerender::LeafTextureFromObj(file, leafTexture);
  }
  if (stand)
  {
    viewer.BaseTriangles = treerender::TriangleCount(mesh);
    viewer.BuildForest(std::move(stand), width, height, distance, offscreen);
  }
  else
  {
    viewer.Build(mesh, width, height, distance, forest, offscreen);
  }
  // The mapper options apply to every tree's mapper; --no-tessellation starts with the
  // CPU-posed base mesh, as the t key does.
  nlohmann::json parameters;
  {
    double centre[3];
    const double diagonal = treerender::CentreAndDiagonal(mesh, centre);
    std::map<std::string, std::string> options = mapperOptions;
    options.erase("--no-tessellation");
    if (viewer.Stand)
    {
      // The CLI's options parsed onto a tessellation mapper of the first tree, then what
      // they set copied to the forest mapper (the same parameters under the same names).
      vtkNew<vtkTreeTessellationMapper> parsed;
      parsed->SetInputData(mesh);
      std::string error;
      if (!treerender::ApplyMapperOptions(
            options, false, parsed, mesh, diagonal, parameters, error))
      {
        return Fail(error);
      }
      vtkTreeForestMapper* m = viewer.Stand->Mapper;
      if (options.count("--max-level"))
      {
        m->SetMaxTessellationLevel(parsed->GetMaxTessellationLevel());
      }
      if (options.count("--max-distance"))
      {
        m->SetMaxTessellationDistance(parsed->GetMaxTessellationDistance());
      }
      if (options.count("--start-distance"))
      {
        m->SetTessellationStartDistance(parsed->GetTessellationStartDistance());
      }
      if (options.count("--displacement"))
      {
        m->SetDisplacementScale(parsed->GetDisplacementScale());
      }
      if (options.count("--cull") || options.count("--no-cull"))
      {
        m->RemoveAllLevelCullDistances();
        for (int level = 0; level < 64; ++level)
        {
          if (parsed->GetLevelCullDistance(level) > 0.0)
          {
            m->SetLevelCullDistance(level, parsed->GetLevelCullDistance(level));
          }
        }
      }
      // the leaves: the CLI's thinning (on by default), fluttering at the wind's strength
      vtkNew<vtkTreeLeafMapper> parsedLeaves;
      if (!treerender::ApplyLeafOptions(
            options, true, parsedLeaves, parsed, diagonal, parameters, error))
      {
        return Fail(error);
      }
      m->SetLeafThinningStartDistance(parsedLeaves->GetThinningStartDistance());
      m->SetLeafFlutterStrength(viewer.Wind);
    }
    for (const auto& tree : viewer.Trees)
    {
      std::string error;
      if (!treerender::ApplyMapperOptions(
            options, false, tree->Mapper, mesh, diagonal, parameters, error) ||
        !treerender::ApplyLeafOptions(
          options, false, tree->Leaves.LeafMapper(), tree->Mapper, diagonal, parameters, error))
      {
        return Fail(error);
      }
    }
    if (mapperOptions.count("--no-tessellation"))
    {
      viewer.Key("t");
      parameters["tessellation"] = false;
    }
  }
  for (const auto& key : keys)
  {
    if (!KnownKey(key)) // now, rather than unnoticed during the run
    {
      return Fail("unknown key '" + key + "' in --keys");
    }
  }

  // Frame 0 compiles the shaders and uploads the tables: it is drawn before the clock
  // starts. Key k is pressed before frame k + 1.
  viewer.Step();
  const Clock::time_point first = Clock::now();
  if (offscreen)
  {
    for (int i = 1; i < frames; ++i)
    {
      if (i - 1 < static_cast<int>(keys.size()))
      {
        viewer.Key(keys[static_cast<std::size_t>(i - 1)]);
      }
      viewer.Step();
    }
  }
  else
  {
    vtkNew<vtkRenderWindowInteractor> interactor;
    vtkNew<ViewerStyle> style;
    style->Owner = &viewer;
    interactor->SetInteractorStyle(style);
    interactor->SetRenderWindow(viewer.Window);
    interactor->Initialize();
    struct Tick
    {
      Viewer* Owner;
      vtkRenderWindowInteractor* Interactor;
      const std::vector<std::string>* Keys;
      int Frames;
    } tick{ &viewer, interactor, &keys, frames };
    vtkNew<vtkCallbackCommand> onTimer;
    onTimer->SetClientData(&tick);
    onTimer->SetCallback(
      [](vtkObject*, unsigned long, void* clientData, void*)
      {
        auto* t = static_cast<Tick*>(clientData);
        const int i = t->Owner->Steps - 1; // ticks so far
        if (i < static_cast<int>(t->Keys->size()))
        {
          // As if typed: through the interactor and the style's key handler.
          const std::string& key = (*t->Keys)[static_cast<std::size_t>(i)];
          t->Interactor->SetKeySym(key.c_str());
          t->Interactor->SetKeyCode(key.size() == 1 ? key[0] : 0);
          t->Interactor->InvokeEvent(vtkCommand::KeyPressEvent, nullptr);
        }
        t->Owner->Step();
        if (t->Frames > 0 && t->Owner->Steps >= t->Frames)
        {
          t->Interactor->SetDone(true); // not TerminateApp: see ViewerStyle::OnChar
        }
      });
    interactor->AddObserver(vtkCommand::TimerEvent, onTimer);
    interactor->CreateRepeatingTimer(frames > 0 ? 1 : 10); // ms; --frames: as fast as it draws
    if (frames == 0 || viewer.Steps < frames)
    {
      interactor->Start();
    }
  }

  const double seconds = std::chrono::duration<double>(Clock::now() - first).count();
  std::string imageError;
  if (!image.empty() && !treerender::WriteWindowPng(viewer.Window, image, imageError))
  {
    return Fail(imageError);
  }
  const double fps = viewer.Steps > 1 && seconds > 0.0 ? (viewer.Steps - 1) / seconds : 0.0;
  if (json)
  {
    nlohmann::json j;
    j["file"] = file;
    j["frames"] = viewer.Steps;
    j["fps"] = fps;
    j["wind"] = viewer.Wind;
    j["still"] = viewer.Still;
    j["maxLevel"] = viewer.MaxLevel();
    j["trees"] = viewer.TreeCount();
    j["tessellation"] = viewer.Tessellation;
    j["primitives"] = viewer.Primitives();
    j["baseTriangles"] = viewer.AllBaseTriangles();
    if (viewer.Stand)
    {
      vtkTreeForestMapper* m = viewer.Stand->Mapper;
      j["forest"] = forestFile;
      j["instancesDrawn"] = m->GetLastInstancesDrawn();
      j["sourceTrees"] = m->GetNumberOfSourceTrees();
      j["failedTrees"] = failedTrees;
      nlohmann::json bounds = nlohmann::json::array();
      for (int c = 0; c < 6; ++c)
      {
        bounds.push_back(m->GetBounds()[c]);
      }
      j["bounds"] = bounds;
    }
    j["posedFrames"] = viewer.PosedSteps;
    j["leaves"] = viewer.LeavesDrawn();
    j["parameters"] = parameters;
    j["distinctTimes"] = viewer.Times.size();
    j["offscreen"] = offscreen;
    std::cout << j.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) << "\n";
  }
  else
  {
    if (viewer.Stand)
    {
      std::cout << "tree-viewer: forest " << forestFile << ": " << viewer.TreeCount() << " trees ("
                << viewer.Stand->Mapper->GetNumberOfSourceTrees() << " sources, "
                << failedTrees.size() << " failed), "
                << viewer.Stand->Mapper->GetLastInstancesDrawn() << " drawn\n";
    }
    std::cout << "tree-viewer: " << viewer.Steps << " frames, " << fps << " frames/s, wind "
              << viewer.Wind << ", max level " << viewer.MaxLevel() << ", tessellation "
              << (viewer.Tessellation ? "on" : "off") << ", " << viewer.Primitives()
              << " primitives, " << viewer.PosedSteps << " frames posed\n";
  }
  return 0;
}
