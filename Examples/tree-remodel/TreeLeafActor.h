// SPDX-License-Identifier: BSD-3-Clause
// The leaves beside the bark, for `tree-remodel render`/`animate` and `tree-viewer`:
// vtkLeafAttacher's output (vtkTreeRemodeler's port 2, or a `remodel --leaves` .vtp),
// posed by the bark's BonePose (the same bone table; or their own vtkWindAnimator with the
// bark's seed and strength) with each leaf's own flutter (vtkLeafFlutter), skinned on the GPU
// by vtkTreeLeafMapper (or on the CPU by vtkSkinDeformer into vtkPolyDataMapper), with a built-in
// alpha-tested leaf texture and two-sided lighting, in the opaque pass (correct depth against the
// bark).
#ifndef TreeLeafActor_h
#define TreeLeafActor_h

#include "TreeArrayNames.h"
#include "vtkActor.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkImageReader2.h"
#include "vtkImageReader2Factory.h"
#include "vtkLeafFlutter.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkProperty.h"
#include "vtkRenderer.h"
#include "vtkShaderProperty.h"
#include "vtkSkinDeformer.h"
#include "vtkSmartPointer.h"
#include "vtkTexture.h"
#include "vtkTreeLeafMapper.h"
#include "vtkUnsignedCharArray.h"
#include "vtkWindAnimator.h"

#include "TreeDataValidation.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <string>
#include <vector>

namespace treerender
{
/// The built-in leaf (vtkTreeLeafMapper::NewBuiltInLeafTexture).
inline vtkSmartPointer<vtkTexture> BuiltInLeafTexture()
{
  return vtk::TakeSmartPointer(vtkTreeLeafMapper::NewBuiltInLeafTexture());
}

/// The leaf texture an OBJ names: the material of its leaf groups (the first `usemtl` under a
/// group or object whose name holds leaf, needle, flower, blossom, frond or foliage), looked
/// up in its `mtllib` files beside it: `map_Kd` (colour, with its own alpha if it has one) and
/// `map_d` (alpha, its first channel; same size as map_Kd). Null, with `note` saying why, when
/// there is none or it cannot be read; the built-in leaf is used then. The OBJ's own leaf
/// texture coordinates are not kept by the reader: the image is laid on vtkLeafAttacher's
/// (v from the stalk to the tip, u across), as leaf images usually are drawn.
inline vtkSmartPointer<vtkTexture> LeafTextureFromObj(const std::string& objFile, std::string& note)
{
  auto lower = [](std::string text)
  {
    std::transform(text.begin(),
      text.end(),
      text.begin(),
      [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return text;
  };
  auto isLeafGroup = [&](const std::string& name)
  {
    const std::string n = lower(name);
    for (const char* pattern :
      { "leaf", "leaves", "needle", "flower", "blossom", "frond", "foliage" })
    {
      if (n.find(pattern) != std::string::npos)
      {
        return true;
      }
    }
    return false;
  };
  auto rest = [](const std::string& line, std::size_t from)
  {
    std::string value = line.substr(std::min(from, line.size()));
    value.erase(0, value.find_first_not_of(" \t"));
    while (!value.empty() && (value.back() == '\r' || value.back() == ' ' || value.back() == '\t'))
    {
      value.pop_back();
    }
    return value;
  };
  const std::string folder = objFile.find('/') == std::string::npos
    ? std::string(".")
    : objFile.substr(0, objFile.rfind('/'));
  std::ifstream obj(objFile);
  std::vector<std::string> libraries;
  std::string group, material;
  for (std::string line; material.empty() && std::getline(obj, line);)
  {
    if (line.rfind("mtllib ", 0) == 0)
    {
      libraries.push_back(rest(line, 7));
    }
    else if (line.rfind("g ", 0) == 0 || line.rfind("o ", 0) == 0)
    {
      group = rest(line, 2);
    }
    else if (line.rfind("usemtl ", 0) == 0 && isLeafGroup(group))
    {
      material = rest(line, 7);
    }
  }
  if (material.empty())
  {
    note = "no leaf material";
    return nullptr;
  }
  std::string colourFile, alphaFile, libraryFolder;
  for (const std::string& library : libraries)
  {
    const std::string path = library.front() == '/' ? library : folder + "/" + library;
    std::ifstream mtl(path);
    bool current = false;
    for (std::string line; std::getline(mtl, line);)
    {
      line = rest(line, 0);
      if (line.rfind("newmtl ", 0) == 0)
      {
        current = rest(line, 7) == material;
      }
      else if (current && (line.rfind("map_Kd ", 0) == 0 || line.rfind("map_d ", 0) == 0))
      {
        // Options (-bm 1 ...) come first: the file is the last word.
        const std::string file = line.substr(line.find_last_of(" \t") + 1);
        const std::string full = file.front() == '/'
          ? file
          : (path.find('/') == std::string::npos ? std::string(".")
                                                 : path.substr(0, path.rfind('/'))) +
            "/" + file;
        (line[4] == 'K' ? colourFile : alphaFile) = full;
      }
    }
  }
  if (colourFile.empty() && alphaFile.empty())
  {
    note = "material '" + material + "' has no map_Kd or map_d";
    return nullptr;
  }
  auto read = [&](const std::string& file) -> vtkSmartPointer<vtkImageData>
  {
    vtkSmartPointer<vtkImageReader2> reader =
      vtk::TakeSmartPointer(vtkImageReader2Factory::CreateImageReader2(file.c_str()));
    if (!reader)
    {
      return nullptr;
    }
    reader->SetFileName(file.c_str());
    reader->Update();
    vtkImageData* image = reader->GetOutput();
    vtkDataArray* scalars = image->GetPointData()->GetScalars();
    if (!scalars || image->GetNumberOfPoints() == 0)
    {
      return nullptr;
    }
    auto copy = vtkSmartPointer<vtkImageData>::New();
    copy->DeepCopy(image);
    return copy;
  };
  vtkSmartPointer<vtkImageData> colour = colourFile.empty() ? nullptr : read(colourFile);
  vtkSmartPointer<vtkImageData> alpha = alphaFile.empty() ? nullptr : read(alphaFile);
  if ((!colourFile.empty() && !colour) || (!alphaFile.empty() && !alpha))
  {
    note = "cannot read " + (!colourFile.empty() && !colour ? colourFile : alphaFile);
    return nullptr;
  }
  vtkImageData* shape = colour ? colour.Get() : alpha.Get();
  int dims[3];
  shape->GetDimensions(dims);
  if (colour && alpha)
  {
    int other[3];
    alpha->GetDimensions(other);
    if (other[0] != dims[0] || other[1] != dims[1])
    {
      note = "map_d " + alphaFile + " is not the size of map_Kd " + colourFile;
      return nullptr;
    }
  }
  // RGBA, 8 bits: the colour's channels (grey repeated; white without map_Kd), the alpha
  // from map_d, else the colour's own, else opaque.
  const vtkIdType n = static_cast<vtkIdType>(dims[0]) * dims[1];
  vtkNew<vtkUnsignedCharArray> rgba;
  rgba->SetNumberOfComponents(4);
  rgba->SetNumberOfTuples(n);
  vtkDataArray* c = colour ? colour->GetPointData()->GetScalars() : nullptr;
  vtkDataArray* a = alpha ? alpha->GetPointData()->GetScalars() : nullptr;
  const double cScale = c && c->GetDataTypeMax() > 255.0 ? 255.0 / c->GetDataTypeMax() : 1.0;
  const double aScale = a && a->GetDataTypeMax() > 255.0 ? 255.0 / a->GetDataTypeMax() : 1.0;
  for (vtkIdType i = 0; i < n; ++i)
  {
    unsigned char* px = rgba->GetPointer(4 * i);
    const int cc = c ? c->GetNumberOfComponents() : 0;
    for (int k = 0; k < 3; ++k)
    {
      px[k] = static_cast<unsigned char>(
        c ? std::clamp(c->GetComponent(i, cc >= 3 ? k : 0) * cScale, 0.0, 255.0) : 255.0);
    }
    px[3] = static_cast<unsigned char>(a ? std::clamp(a->GetComponent(i, 0) * aScale, 0.0, 255.0)
        : (cc == 4 || cc == 2) ? std::clamp(c->GetComponent(i, cc - 1) * cScale, 0.0, 255.0)
                               : 255.0);
  }
  vtkNew<vtkImageData> image;
  image->SetDimensions(dims[0], dims[1], 1);
  image->GetPointData()->SetScalars(rgba);
  auto texture = vtkSmartPointer<vtkTexture>::New();
  texture->SetInputData(image);
  texture->InterpolateOn();
  texture->EdgeClampOn();
  note = colourFile.empty() ? alphaFile : colourFile;
  return texture;
}

/// Leaves a .vtp or the remodeler gave: point BoneIds/BoneWeights and the bone table,
/// checked as the bark is. False with the reason otherwise.
inline bool LeavesArePoseable(vtkPolyData* leaves, std::string& error)
{
  if (!leaves->GetPointData()->GetArray(treeremodel::arrays::BoneIds) ||
    !leaves->GetPointData()->GetArray(treeremodel::arrays::BoneWeights) ||
    !leaves->GetFieldData()->GetArray(treeremodel::arrays::BoneStart))
  {
    error = "leaves without bones (no point BoneIds/BoneWeights or field BoneStart: not "
            "remodel --leaves output)";
    return false;
  }
  return treeremodel::ValidateRemodelledTree(leaves,
    treeremodel::TreePoints | treeremodel::TreeCells | treeremodel::TreeAttributeSizes |
      treeremodel::TreePointBones | treeremodel::TreeNormals | treeremodel::TreeBoneHierarchy |
      treeremodel::TreeLeaves | treeremodel::TreeLeafBones,
    error);
}

/// Distinct leaves (LeafIds) of an attached leaf set.
inline long long LeafCount(vtkPolyData* leaves)
{
  vtkDataArray* ids =
    leaves ? leaves->GetCellData()->GetArray(treeremodel::arrays::LeafId) : nullptr;
  if (!ids)
  {
    return 0;
  }
  std::vector<long long> values(static_cast<std::size_t>(ids->GetNumberOfTuples()));
  for (vtkIdType c = 0; c < ids->GetNumberOfTuples(); ++c)
  {
    values[static_cast<std::size_t>(c)] = static_cast<long long>(ids->GetComponent(c, 0));
  }
  std::sort(values.begin(), values.end());
  return static_cast<long long>(std::unique(values.begin(), values.end()) - values.begin());
}

/// The leaves whose bone's level the tessellation mapper would not cull, seen from `eye`
/// (world units, rest pose): a leaf goes with its twig. The distance is the eye's to the
/// leaf's attach point; the mapper measures each face's, so a leaf can go a little before
/// or after the last face of its twig. `leaves` itself when nothing is culled.
template<typename Mapper>
vtkSmartPointer<vtkPolyData> LeavesNotCulled(vtkPolyData* leaves,
  Mapper* mapper,
  const double eye[3])
{
  vtkDataArray* bone = leaves->GetCellData()->GetArray(treeremodel::arrays::LeafBone);
  vtkDataArray* attach = leaves->GetCellData()->GetArray(treeremodel::arrays::LeafAttachPoint);
  vtkDataArray* level = leaves->GetFieldData()->GetArray(treeremodel::arrays::BoneLevel);
  if (!bone || !attach || !level)
  {
    return leaves;
  }
  vtkNew<vtkCellArray> polys;
  std::vector<vtkIdType> kept;
  for (vtkIdType c = 0; c < leaves->GetNumberOfCells(); ++c)
  {
    const auto b = static_cast<vtkIdType>(bone->GetComponent(c, 0));
    const double cull = b >= 0 && b < level->GetNumberOfTuples()
      ? mapper->GetLevelCullDistance(static_cast<int>(level->GetComponent(b, 0)))
      : 0.0;
    double a[3];
    attach->GetTuple(c, a);
    const double d = std::sqrt((a[0] - eye[0]) * (a[0] - eye[0]) +
      (a[1] - eye[1]) * (a[1] - eye[1]) + (a[2] - eye[2]) * (a[2] - eye[2]));
    if (cull <= 0.0 || d <= cull)
    {
      kept.push_back(c);
    }
  }
  if (kept.size() == static_cast<std::size_t>(leaves->GetNumberOfCells()))
  {
    return leaves;
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->SetPoints(leaves->GetPoints());
  out->GetPointData()->ShallowCopy(leaves->GetPointData());
  out->GetFieldData()->ShallowCopy(leaves->GetFieldData());
  vtkCellData* in = leaves->GetCellData();
  out->GetCellData()->CopyAllocate(in, static_cast<vtkIdType>(kept.size()));
  for (const vtkIdType c : kept)
  {
    vtkIdType n = 0;
    const vtkIdType* pts = nullptr;
    leaves->GetPolys()->GetCellAtId(c, n, pts);
    const vtkIdType id = polys->InsertNextCell(n, pts);
    out->GetCellData()->CopyData(in, c, id);
  }
  out->SetPolys(polys);
  return out;
}

/// The leaves of one tree, drawn beside its bark.
struct LeafLayer
{
  vtkNew<vtkWindAnimator> Wind;      // the leaves' own poses, where the bark's are not given
  vtkNew<vtkPolyData> WithBarkPoses; // the leaves, shallow, with the bark's BonePose
  vtkNew<vtkLeafFlutter> Flutter;    // each leaf's own turn, before the bones' pose
  vtkNew<vtkSkinDeformer> Pose;      // the CPU path only
  vtkSmartPointer<vtkPolyDataMapper> Mapper;
  vtkNew<vtkActor> Actor;
  bool Animated = false;
  bool Gpu = true;
  bool Shown = true;    // the user's switch (SetShown)
  bool Skipped = false; // the last SetTime found every leaf culled or thinned away
  bool OnBarkPoses = false;
  vtkDataArray* BarkBones = nullptr; // identity only: the bone table last found equal
  vtkMTimeType BarkBonesTime = 0;

  /// Draws `leaves`, posed by the wind at `strength` when `animated`: skinned on the GPU
  /// (vtkTreeLeafMapper), or with `gpu` false on the CPU (vtkSkinDeformer). `texture`:
  /// the leaf image (LeafTextureFromObj), null for the built-in leaf.
  void Setup(vtkPolyData* leaves,
    bool animated,
    double strength,
    bool gpu = true,
    vtkTexture* texture = nullptr)
  {
    this->Animated = animated;
    this->Gpu = gpu;
    this->Mapper = gpu
      ? vtkSmartPointer<vtkPolyDataMapper>(vtkSmartPointer<vtkTreeLeafMapper>::New())
      : vtkSmartPointer<vtkPolyDataMapper>::New();
    if (animated)
    {
      this->Wind->SetInputData(leaves);
      this->Wind->SetWindStrength(strength);
      this->WithBarkPoses->ShallowCopy(leaves); // its own field data: the poses go there
      this->OnBarkPoses = false;
      this->Flutter->SetInputConnection(this->Wind->GetOutputPort());
      this->Flutter->SetWindStrength(strength);
      this->Pose->SetInputConnection(this->Flutter->GetOutputPort());
      this->Mapper->SetInputConnection(
        gpu ? this->Flutter->GetOutputPort() : this->Pose->GetOutputPort());
    }
    else
    {
      this->Mapper->SetInputData(leaves);
    }
    this->Mapper->ScalarVisibilityOff();
    this->Actor->SetMapper(this->Mapper);
    vtkTreeLeafMapper::SetUpLeafActor(this->Actor, texture);
  }

  /// The GPU leaf mapper (its level of detail: thinning, culls, the drawn count); null on
  /// the CPU path.
  vtkTreeLeafMapper* LeafMapper() const { return vtkTreeLeafMapper::SafeDownCast(this->Mapper); }

  /// Shows or hides the leaves (the actor's visibility; SetTime may also hide them).
  void SetShown(bool shown)
  {
    this->Shown = shown;
    this->Actor->SetVisibility(shown && !this->Skipped);
  }

  /// Leaves the last draw drew: 0 while hidden or skipped.
  long long LeavesDrawn() const
  {
    vtkTreeLeafMapper* mapper = this->LeafMapper();
    return this->Shown && !this->Skipped && mapper ? mapper->GetLastDrawnLeafCount() : 0;
  }

  /// Poses the leaves at `seconds` with their own animator (the bark's seed, strength and
  /// direction must be set on Wind for the same poses).
  void SetTime(double seconds) { this->SetTime(seconds, nullptr, nullptr); }

  /// Poses the leaves at `seconds` with the bark's poses: `barkPosed` is the bark's
  /// vtkWindAnimator output at that time (its BonePose applies directly when its bone
  /// table is the leaves'; else the leaves' own animator poses them). With `renderer`, when
  /// the leaf mapper finds that its camera would draw no leaf (all culled with their twigs
  /// or thinned away), nothing is updated and the actor is hidden for that frame: the next
  /// frame that draws one poses them first, so they never show a stale pose.
  void SetTime(double seconds, vtkPolyData* barkPosed, vtkRenderer* renderer = nullptr)
  {
    if (!this->Animated)
    {
      return;
    }
    vtkTreeLeafMapper* mapper = this->LeafMapper();
    this->Skipped =
      renderer && mapper && this->Shown && mapper->CountLeavesToDraw(renderer, this->Actor) == 0;
    this->Actor->SetVisibility(this->Shown && !this->Skipped);
    if (this->Skipped)
    {
      return;
    }
    vtkDataArray* poses =
      barkPosed ? barkPosed->GetFieldData()->GetArray(treeremodel::arrays::BonePose) : nullptr;
    const bool shared = poses && this->SameBones(barkPosed);
    if (shared != this->OnBarkPoses)
    {
      this->OnBarkPoses = shared;
      shared ? this->Flutter->SetInputData(this->WithBarkPoses)
             : this->Flutter->SetInputConnection(this->Wind->GetOutputPort());
    }
    if (shared)
    {
      this->WithBarkPoses->GetFieldData()->AddArray(poses); // replaces the last frame's
    }
    (this->Gpu ? static_cast<vtkAlgorithm*>(this->Flutter) : this->Pose)->UpdateTimeStep(seconds);
  }

private:
  /// Whether `bark`'s bone table (BoneStart, BoneEnd) is the leaves' (checked again only
  /// when the bark's array changes).
  bool SameBones(vtkPolyData* bark)
  {
    vtkDataArray* start = bark->GetFieldData()->GetArray(treeremodel::arrays::BoneStart);
    if (start && start == this->BarkBones && start->GetMTime() == this->BarkBonesTime)
    {
      return true;
    }
    this->BarkBones = nullptr;
    for (const char* name : { treeremodel::arrays::BoneStart, treeremodel::arrays::BoneEnd })
    {
      vtkDataArray* a = bark->GetFieldData()->GetArray(name);
      vtkDataArray* b = this->WithBarkPoses->GetFieldData()->GetArray(name);
      if (!a || !b || a->GetNumberOfTuples() != b->GetNumberOfTuples() ||
        a->GetNumberOfComponents() != 3 || b->GetNumberOfComponents() != 3)
      {
        return false;
      }
      for (vtkIdType i = 0; i < a->GetNumberOfTuples(); ++i)
      {
        for (int k = 0; k < 3; ++k)
        {
          if (a->GetComponent(i, k) != b->GetComponent(i, k))
          {
            return false;
          }
        }
      }
    }
    this->BarkBones = start;
    this->BarkBonesTime = start->GetMTime();
    return true;
  }
};
} // namespace treerender

#endif
