// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeTessellationMapper.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDataArrayRange.h"
#include "vtkDataSetAttributes.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkHardwareSelector.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationIntegerVectorKey.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLCellToVTKCellMap.h"
#include "vtkOpenGLHelper.h"
#include "vtkOpenGLIndexBufferObject.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLShaderCache.h"
#include "vtkOpenGLVertexArrayObject.h"
#include "vtkOpenGLVertexBufferObject.h"
#include "vtkOpenGLVertexBufferObjectGroup.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkProperty.h"
#include "vtkRenderer.h"
#include "vtkShader.h"
#include "vtkShaderProgram.h"
#include "vtkTexture.h"
#include "vtkTextureObject.h"
#include "vtkWindAnimator.h"
#include "vtk_glew.h"

#include "TreeArrayNames.h"
#include "TreeDataValidation.h"
#include "TreeGPUTables.h"
#include "TreePolyDataState.h"
#include "TreeRefinement.h"
#include "TreeRefinementMath.h"
#include "TreeRunCulling.h"
#include "TreeTablePacker.h"
#include "TreeTessellationProgram.h"
#include "TreeTessellationShaders.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkTreeTessellationMapper);

namespace
{
// Patches per draw call. Mesa's llvmpipe (22.3) restarts the control stage's
// gl_PrimitiveID within large draws (measured: right up to 256 patches, wrong from
// 384), which would give faces other faces' data; so patches are drawn in batches,
// gl_PrimitiveID offset by a uniform. Runs of culled faces are skipped between
// batches (see CulledRuns).
constexpr std::size_t PatchBatch = 256;

vtkDataArray* FieldArray(vtkPolyData* poly, const char* name)
{
  return poly->GetFieldData() ? poly->GetFieldData()->GetArray(name) : nullptr;
}

}

//------------------------------------------------------------------------------
vtkTreeTessellationMapper::vtkTreeTessellationMapper()
{
  // The bones are model coordinates; the vertex buffer must stay in that frame.
  this->SetVBOShiftScaleMethod(vtkOpenGLVertexBufferObject::DISABLE_SHIFT_SCALE);
  this->Tables = std::make_unique<treeremodel::TreeTableSummary>();
  this->GPUTables = std::make_unique<treeremodel::TreeGPUTables>(this);
}

vtkTreeTessellationMapper::~vtkTreeTessellationMapper()
{
  this->SetDisplacementMap(nullptr);
}

//------------------------------------------------------------------------------
void vtkTreeTessellationMapper::SetDisplacementMap(vtkImageData* image)
{
  vtkSetObjectBodyMacro(DisplacementMap, vtkImageData, image);
}

void vtkTreeTessellationMapper::SetBonePoses(vtkDataArray* poses)
{
  // No Modified(): the mapper's MTime would rebuild every vertex buffer, and only
  // the pose texture depends on this (UpdatePoseData compares the array itself).
  this->BonePoses = poses;
}

vtkDataArray* vtkTreeTessellationMapper::GetBonePoses()
{
  return this->BonePoses;
}

vtkIdType vtkTreeTessellationMapper::GetLastUploadedPoses() const
{
  return this->GPUTables->GetLastUploadedPoses();
}

vtkIdType vtkTreeTessellationMapper::GetNumberOfTableUploads() const
{
  return this->GPUTables->GetNumberOfTableUploads();
}

vtkDataArray* vtkTreeTessellationMapper::CurrentBonePoses(vtkPolyData* input)
{
  if (this->BonePoses)
  {
    return this->BonePoses;
  }
  return input ? FieldArray(input, treeremodel::arrays::BonePose) : nullptr;
}

//------------------------------------------------------------------------------
// Any input's points and cells are read by the bounds and the standard path; a tree's
// tables by the uploads. Checked again only when one of the objects they come from is
// replaced or modified (the poses are checked on their own, in UpdatePoseData), so an
// animated input costs a comparison per frame and an invalid one is reported once.
bool vtkTreeTessellationMapper::InputIsValid(vtkPolyData* input)
{
  std::vector<std::uintptr_t> state;
  treeremodel::AppendPolyDataState(state, input, treeremodel::IsBonePoseArray);
  if (state != this->CheckedInputState)
  {
    this->CheckedInputState = std::move(state);
    unsigned parts = treeremodel::TreePoints | treeremodel::TreeCells |
      treeremodel::TreeAttributeSizes | treeremodel::TreeNormals;
    if (treeremodel::HasTreeTableArrays(input))
    {
      parts |= treeremodel::TreeTriangles | treeremodel::TreeFaceBones |
        treeremodel::TreeBoneShape | treeremodel::TreeTextureCoordinates;
    }
    std::string error;
    this->CheckedInputValid = treeremodel::ValidateRemodelledTree(input, parts, error);
    if (!this->CheckedInputValid)
    {
      vtkErrorMacro(<< "Invalid input, not drawn: " << error << ".");
    }
  }
  if (!this->CheckedInputValid)
  {
    // nothing of it is drawn, also where the renderer culls it for its empty bounds
    this->LastPrimitivesGenerated = 0;
    this->PrimitivesQueryPending = false;
    this->LastSkippedPatches = 0;
    this->LastDrawTessellated = false;
    this->LastDrawPosed = false;
  }
  return this->CheckedInputValid;
}

void vtkTreeTessellationMapper::RenderPiece(vtkRenderer* ren, vtkActor* act)
{
  // The superclass updates the input and then reads its cells: the update is done here
  // first, so that an invalid input is refused before anything reads it.
  if (!this->Static && this->GetNumberOfInputConnections(0) > 0)
  {
    this->GetInputAlgorithm()->Update();
  }
  vtkPolyData* input = this->GetInput();
  if (input && !this->InputIsValid(input))
  {
    return;
  }
  this->Superclass::RenderPiece(ren, act);
}

//------------------------------------------------------------------------------
namespace
{
using treeremodel::PosedBonesOf;
using treeremodel::SameBones;

// Grows `bounds` by both ends of each bone that `bones` lists under its pose (row-major
// 3x4 or 4x4); `pose(b)`, `start(b)` and `end(b)` give indexable rows and points.
template<typename Pose, typename Start, typename End, typename Bones>
void GrowByPosedEnds(const Pose& pose,
  const Start& start,
  const End& end,
  const Bones& bones,
  double bounds[6])
{
  double low[3], high[3];
  for (int i = 0; i < 3; ++i)
  {
    low[i] = bounds[2 * i];
    high[i] = bounds[2 * i + 1];
  }
  for (const auto bone : bones)
  {
    const auto b = static_cast<vtkIdType>(bone);
    const auto m = pose(b);
    for (const auto& p : { start(b), end(b) })
    {
      for (int i = 0; i < 3; ++i)
      {
        const double q = static_cast<double>(m[4 * i]) * p[0] +
          static_cast<double>(m[4 * i + 1]) * p[1] + static_cast<double>(m[4 * i + 2]) * p[2] +
          static_cast<double>(m[4 * i + 3]);
        if (std::isfinite(q))
        {
          low[i] = std::min(low[i], q);
          high[i] = std::max(high[i], q);
        }
      }
    }
  }
  for (int i = 0; i < 3; ++i)
  {
    bounds[2 * i] = low[i];
    bounds[2 * i + 1] = high[i];
  }
}

// What the bounds of the mesh and of the unposed bones depend on: the mesh's points and
// cells, the bone ends, the widths, the poses' shape (not their values) and the scale.
std::vector<std::uintptr_t> StaticBoundsInputs(vtkPolyData* input,
  vtkDataArray* poses,
  std::uintptr_t scaleBits)
{
  std::vector<std::uintptr_t> state;
  state.push_back(reinterpret_cast<std::uintptr_t>(input));
  treeremodel::AppendPointsAndCellsState(state, input);
  for (const char* name : { treeremodel::arrays::BoneStart,
         treeremodel::arrays::BoneEnd,
         treeremodel::arrays::BoneBranchRootWidth })
  {
    treeremodel::AppendObjectState(state, FieldArray(input, name));
  }
  state.push_back(static_cast<std::uintptr_t>(poses->GetNumberOfTuples()));
  state.push_back(static_cast<std::uintptr_t>(poses->GetNumberOfComponents()));
  state.push_back(scaleBits);
  return state;
}
}

void vtkTreeTessellationMapper::ComputeBounds()
{
  vtkPolyData* input = this->GetInput();
  vtkDataArray* poses = this->CurrentBonePoses(input);
  // The input's MTime covers its field data (bone tables, an in-place pose array); a pose
  // array set on the mapper is seen on its own.
  const double scale = this->Parameters.DisplacementScale;
  std::uintptr_t scaleBits = 0;
  std::memcpy(&scaleBits, &scale, std::min(sizeof(scale), sizeof(scaleBits)));
  const std::vector<std::uintptr_t> state = { reinterpret_cast<std::uintptr_t>(input),
    input ? static_cast<std::uintptr_t>(input->GetMTime()) : 0,
    reinterpret_cast<std::uintptr_t>(poses),
    poses ? static_cast<std::uintptr_t>(poses->GetMTime()) : 0,
    scaleBits };
  if (input && state == this->BoundsState)
  {
    std::copy(this->CachedBounds, this->CachedBounds + 6, this->Bounds);
    return;
  }
  this->BoundsState.clear();
  if (input && !this->InputIsValid(input))
  {
    this->StaticBoundsState.clear();
    vtkMath::UninitializeBounds(this->Bounds); // the cells are not to be read
    return;
  }
  auto finish = [&](double pad)
  {
    for (int i = 0; i < 3; ++i)
    {
      this->Bounds[2 * i] -= pad;
      this->Bounds[2 * i + 1] += pad;
    }
    std::copy(this->Bounds, this->Bounds + 6, this->CachedBounds);
    this->BoundsState = state;
  };
  // An animated frame whose posed bones are listed: the mesh's and the other bones' bounds
  // are kept, and only the posed bones are walked.
  int listed = 0;
  const int* posedBones =
    input && poses ? PosedBonesOf(poses, poses->GetNumberOfTuples(), listed) : nullptr;
  std::vector<std::uintptr_t> staticState;
  if (posedBones)
  {
    staticState = StaticBoundsInputs(input, poses, scaleBits);
    if (staticState == this->StaticBoundsState &&
      SameBones(this->StaticPosedBones, posedBones, listed))
    {
      std::copy(this->StaticBounds, this->StaticBounds + 6, this->Bounds);
      this->GrowBoundsByPosedBones(input, &this->StaticPosedBones);
      finish(this->StaticPad);
      return;
    }
  }
  this->StaticBoundsState.clear();
  this->Superclass::ComputeBounds();
  if (!input || !vtkMath::AreBoundsInitialized(this->Bounds))
  {
    return;
  }
  double pad = 0.0;
  if (vtkDataArray* root = FieldArray(input, treeremodel::arrays::BoneBranchRootWidth))
  {
    for (vtkIdType i = 0; i < root->GetNumberOfTuples(); ++i)
    {
      pad = std::max(pad, 0.5 * root->GetComponent(i, 0));
    }
  }
  pad *= 1.0 + std::fabs(scale);
  if (posedBones)
  {
    // min and max are exact: the unposed bones first, then the posed ones, give the bounds
    // of all bones at once
    std::vector<int> unposed;
    unposed.reserve(static_cast<std::size_t>(poses->GetNumberOfTuples() - listed));
    for (int b = 0, i = 0; b < poses->GetNumberOfTuples(); ++b)
    {
      if (i < listed && posedBones[i] == b)
      {
        ++i;
      }
      else
      {
        unposed.push_back(b);
      }
    }
    if (this->GrowBoundsByPosedBones(input, &unposed))
    {
      std::copy(this->Bounds, this->Bounds + 6, this->StaticBounds);
      this->StaticPad = pad;
      this->StaticPosedBones.assign(posedBones, posedBones + listed);
      this->StaticBoundsState = std::move(staticState);
      this->GrowBoundsByPosedBones(input, &this->StaticPosedBones);
    }
  }
  else
  {
    this->GrowBoundsByPosedBones(input, nullptr);
  }
  finish(pad);
}

//------------------------------------------------------------------------------
// A posed tree reaches where its posed bones (plus the widest radius) reach.
bool vtkTreeTessellationMapper::GrowBoundsByPosedBones(vtkPolyData* input,
  const std::vector<int>* bones)
{
  vtkDataArray* poses = this->CurrentBonePoses(input);
  vtkDataArray* start = FieldArray(input, treeremodel::arrays::BoneStart);
  vtkDataArray* end = FieldArray(input, treeremodel::arrays::BoneEnd);
  if (!poses || !start || !end || start->GetNumberOfComponents() != 3 ||
    end->GetNumberOfComponents() != 3 || poses->GetNumberOfTuples() != start->GetNumberOfTuples() ||
    end->GetNumberOfTuples() != start->GetNumberOfTuples() ||
    (poses->GetNumberOfComponents() != 12 && poses->GetNumberOfComponents() != 16))
  {
    return false;
  }
  const treeremodel::AllBones all{ start->GetNumberOfTuples() };
  // The remodeler's and the animator's float arrays (every frame of an animation) are read
  // in place; anything else through the generic vtkDataArray API.
  auto* poseFloats = vtkFloatArray::FastDownCast(poses);
  auto* startFloats = vtkFloatArray::FastDownCast(start);
  auto* endFloats = vtkFloatArray::FastDownCast(end);
  auto grow = [&](const auto& pose, const auto& from, const auto& to)
  {
    if (bones)
    {
      GrowByPosedEnds(pose, from, to, *bones, this->Bounds);
    }
    else
    {
      GrowByPosedEnds(pose, from, to, all, this->Bounds);
    }
  };
  if (poseFloats && startFloats && endFloats)
  {
    const int stride = poseFloats->GetNumberOfComponents();
    const float* pose = poseFloats->GetPointer(0);
    const float* s = startFloats->GetPointer(0);
    const float* e = endFloats->GetPointer(0);
    grow([pose, stride](vtkIdType b) { return pose + stride * b; },
      [s](vtkIdType b) { return s + 3 * b; },
      [e](vtkIdType b) { return e + 3 * b; });
    return true;
  }
  const auto poseTuples = vtk::DataArrayTupleRange(poses);
  const auto startTuples = vtk::DataArrayTupleRange<3>(start);
  const auto endTuples = vtk::DataArrayTupleRange<3>(end);
  grow([&poseTuples](vtkIdType b) { return poseTuples[b]; },
    [&startTuples](vtkIdType b) { return startTuples[b]; },
    [&endTuples](vtkIdType b) { return endTuples[b]; });
  return true;
}

//------------------------------------------------------------------------------
bool vtkTreeTessellationMapper::ContextSupportsTessellation(vtkOpenGLRenderWindow* renWin)
{
  if (renWin != this->CheckedWindow || this->ContextMajor < 0)
  {
    int major = 0, minor = 0;
    renWin->GetOpenGLVersion(major, minor);
    this->ContextMajor = major;
    this->CheckedWindow = renWin;
  }
  if (this->ContextMajor >= 4 && glPatchParameteri != nullptr)
  {
    return true;
  }
  if (!this->WarnedNoTessellation)
  {
    vtkWarningMacro(<< "The OpenGL context (version " << this->ContextMajor
                    << ") has no tessellation shaders (OpenGL 4.0): drawing the base mesh.");
    this->WarnedNoTessellation = true;
  }
  return false;
}

bool vtkTreeTessellationMapper::CanTessellate(vtkRenderer* ren, vtkActor* act)
{
  if (!this->Tessellation || this->ProgramFailed || ren->GetSelector() != nullptr)
  {
    return false;
  }
  vtkProperty* prop = act->GetProperty();
  if (prop->GetRepresentation() != VTK_SURFACE || prop->GetEdgeVisibility())
  {
    return false;
  }
  auto* renWin = static_cast<vtkOpenGLRenderWindow*>(ren->GetRenderWindow());
  if (!this->ContextSupportsTessellation(renWin))
  {
    return false;
  }
  return this->GPUTables->UpdateTreeData(renWin, this->CurrentInput, PatchBatch, *this->Tables);
}

//------------------------------------------------------------------------------
//------------------------------------------------------------------------------
// As the superclass decides, but watching what the vertex buffers are built from (the
// points, the cells, the point and cell arrays and which are active) instead of the
// polydata's MTime: an animated input is a new shallow copy every frame that differs
// only in its BonePose, which goes to the GPU through UpdatePoseData.
bool vtkTreeTessellationMapper::GetNeedToRebuildBufferObjects(vtkRenderer* ren, vtkActor* act)
{
  vtkPolyData* poly = this->CurrentInput;
  if (!poly)
  {
    return this->Superclass::GetNeedToRebuildBufferObjects(ren, act);
  }
  this->TempState.Clear();
  this->TempState.Append(act->GetProperty()->GetMTime(), "actor mtime");
  this->TempState.Append(act->GetTexture() ? act->GetTexture()->GetMTime() : 0, "texture mtime");
  auto watch = [this](vtkObject* o, const char* what)
  {
    this->TempState.Append(reinterpret_cast<std::uintptr_t>(o), what);
    this->TempState.Append(o ? o->GetMTime() : 0, what);
  };
  watch(poly->GetPoints(), "points");
  watch(poly->GetVerts(), "verts");
  watch(poly->GetLines(), "lines");
  watch(poly->GetPolys(), "polys");
  watch(poly->GetStrips(), "strips");
  for (vtkDataSetAttributes* attributes :
    { static_cast<vtkDataSetAttributes*>(poly->GetPointData()),
      static_cast<vtkDataSetAttributes*>(poly->GetCellData()) })
  {
    for (int i = 0; i < attributes->GetNumberOfArrays(); ++i)
    {
      watch(attributes->GetAbstractArray(i), "array");
    }
    for (int a = 0; a < vtkDataSetAttributes::NUM_ATTRIBUTES; ++a)
    {
      this->TempState.Append(
        reinterpret_cast<std::uintptr_t>(attributes->GetAttribute(a)), "active");
    }
  }
  // field data can colour too (SCALAR_MODE_USE_FIELD_DATA); the poses cannot
  vtkFieldData* fd = poly->GetFieldData();
  for (int i = 0; fd && i < fd->GetNumberOfArrays(); ++i)
  {
    vtkAbstractArray* array = fd->GetAbstractArray(i);
    if (!array->GetName() || std::string(array->GetName()) != treeremodel::arrays::BonePose)
    {
      watch(array, "field array");
    }
  }
  if (this->VBOBuildState != this->TempState || this->VBOBuildTime < this->GetMTime())
  {
    this->VBOBuildState = this->TempState;
    return true;
  }
  return false;
}

//------------------------------------------------------------------------------
void vtkTreeTessellationMapper::RenderPieceStart(vtkRenderer* ren, vtkActor* act)
{
  this->Superclass::RenderPieceStart(ren, act);
  this->Tessellating = this->CanTessellate(ren, act);
  if (this->Tessellating)
  {
    auto* renWin = static_cast<vtkOpenGLRenderWindow*>(ren->GetRenderWindow());
    this->GPUTables->UpdateLevelData(renWin, this->Parameters, this->GetMTime(), *this->Tables);
    this->GPUTables->UpdateDisplacementTexture(renWin, this->DisplacementMap);
    this->Posed = this->GPUTables->UpdatePoseData(
      renWin, this->CurrentBonePoses(this->CurrentInput), *this->Tables);
    this->GPUTables->Activate(this->Posed);
    this->TexturesActive = true;
  }
}

// The model-to-eye matrix of a draw: the camera's model-view times the actor's matrix.
namespace
{
void ModelToEye(vtkRenderer* ren, vtkActor* act, vtkMatrix4x4* modelToEye)
{
  vtkMatrix4x4::Multiply4x4(
    ren->GetActiveCamera()->GetModelViewTransformMatrix(), act->GetMatrix(), modelToEye);
}

// The rest-pose bone ends, levels and branches of `input`, for treeremodel::BoneRunSpheres.
treeremodel::CullBones CullBonesOf(vtkPolyData* input)
{
  treeremodel::CullBones bones;
  vtkDataArray* start = FieldArray(input, treeremodel::arrays::BoneStart);
  vtkDataArray* end = FieldArray(input, treeremodel::arrays::BoneEnd);
  vtkDataArray* level = FieldArray(input, treeremodel::arrays::BoneLevel);
  vtkDataArray* branch = FieldArray(input, treeremodel::arrays::BoneBranch);
  const vtkIdType n = start && end && level
    ? std::min({ start->GetNumberOfTuples(), end->GetNumberOfTuples(), level->GetNumberOfTuples() })
    : 0;
  bones.Starts.resize(3 * static_cast<std::size_t>(n));
  bones.Ends.resize(3 * static_cast<std::size_t>(n));
  bones.Levels.resize(static_cast<std::size_t>(n));
  for (vtkIdType b = 0; b < n; ++b)
  {
    start->GetTuple(b, &bones.Starts[3 * b]);
    end->GetTuple(b, &bones.Ends[3 * b]);
    bones.Levels[b] = level->GetComponent(b, 0);
  }
  for (vtkIdType b = 0; branch && b < std::min(n, branch->GetNumberOfTuples()); ++b)
  {
    bones.Branches.push_back(branch->GetComponent(b, 0));
  }
  return bones;
}
}

// The decision is treeremodel::CulledRuns' (TreeRunCulling.h), from this draw's matrices.
std::vector<char> vtkTreeTessellationMapper::CulledRuns(vtkRenderer* ren, vtkActor* act)
{
  if (this->Parameters.LevelCullDistances.empty())
  {
    return std::vector<char>(this->Tables->Runs.size(), 0);
  }
  vtkNew<vtkMatrix4x4> modelToEye;
  ModelToEye(ren, act, modelToEye);
  return treeremodel::CulledRuns(this->Tables->Runs, modelToEye->GetData(), this->Parameters);
}

int vtkTreeTessellationMapper::GetDeepestDrawnLevel(vtkRenderer* ren, vtkActor* act)
{
  vtkPolyData* input = this->GetInput();
  if (!ren || !act || !ren->GetActiveCamera() || !input || !this->Tessellation ||
    !this->LastDrawTessellated || !this->GPUTables->IsCurrent(input))
  {
    return -1;
  }
  const int numLevels = this->Tables->NumberOfLevels;
  if (this->BoneSpheresTime != this->GPUTables->GetTreeDataTime())
  {
    this->BoneSpheres = treeremodel::BoneRunSpheres(CullBonesOf(input), numLevels);
    this->BoneSpheresTime = this->GPUTables->GetTreeDataTime();
    this->LevelSpheres =
      treeremodel::LevelSpheres(this->Tables->Runs, this->BoneSpheres, numLevels);
  }
  vtkNew<vtkMatrix4x4> modelToEye;
  ModelToEye(ren, act, modelToEye);
  // asked before every frame: an unmoved camera, actor, tree and parameters give the last
  // answer (the parameters' setters mark the mapper modified)
  const vtkMTimeType tables = this->GPUTables->GetTreeDataTime(), state = this->GetMTime();
  if (!this->LevelCache)
  {
    this->LevelCache = std::make_unique<treeremodel::DeepestLevelCache>();
  }
  const int kept = this->LevelCache->Find(modelToEye->GetData(), tables, state);
  if (kept >= -1)
  {
    return kept;
  }
  const int level = treeremodel::DeepestDrawnLevel(this->Tables->Runs,
    this->BoneSpheres,
    this->LevelSpheres,
    numLevels,
    modelToEye->GetData(),
    this->Parameters);
  this->LevelCache->Store(modelToEye->GetData(), tables, state, level);
  return level;
}

void vtkTreeTessellationMapper::DrawPatchBatch(std::size_t first, std::size_t count, int numVerts)
{
  glDrawRangeElements(GL_PATCHES,
    0,
    static_cast<GLuint>(numVerts - 1),
    static_cast<GLsizei>(3 * count),
    GL_UNSIGNED_INT,
    reinterpret_cast<const void*>(first * 3 * sizeof(GLuint)));
}

void vtkTreeTessellationMapper::RenderPieceDraw(vtkRenderer* ren, vtkActor* act)
{
  if (this->PrimitivesQuery == 0)
  {
    glGenQueries(1, &this->PrimitivesQuery);
  }
  this->ReadPrimitivesQuery(); // the last frame's, finished by now
  glBeginQuery(GL_PRIMITIVES_GENERATED, this->PrimitivesQuery);

  vtkOpenGLHelper& tris = this->Primitives[vtkOpenGLPolyDataMapper::PrimitiveTris];
  bool drawn = false;
  if (this->Tessellating && tris.IBO->IndexCount)
  {
    this->UpdateShaders(tris, ren, act);
    if (this->Tessellating) // still, unless the program could not be built
    {
      const int numVerts = this->VBOs->GetNumberOfTuples("vertexMC");
      glPatchParameteri(GL_PATCH_VERTICES, 3);
      tris.IBO->Bind();
      const std::size_t total = tris.IBO->IndexCount / 3;
      const std::vector<char> culled = this->CulledRuns(ren, act);
      this->LastSkippedPatches = 0;
      // Consecutive drawn runs are merged into draws of at most PatchBatch patches.
      std::size_t first = 0, count = 0;
      auto flush = [&]()
      {
        if (count > 0)
        {
          tris.Program->SetUniformi("treePrimitiveBase", static_cast<int>(first));
          this->DrawPatchBatch(first, count, numVerts);
        }
        count = 0;
      };
      for (std::size_t r = 0; r < this->Tables->Runs.size(); ++r)
      {
        const treeremodel::PatchRun& run = this->Tables->Runs[r];
        if (run.First + run.Count > total)
        {
          break; // not the triangles the runs were made for
        }
        if (culled[r])
        {
          flush(); // every face of the run is beyond its level's cull distance
          this->LastSkippedPatches += static_cast<vtkIdType>(run.Count);
          continue;
        }
        if (count > 0 && (first + count != run.First || count + run.Count > PatchBatch))
        {
          flush();
        }
        if (count == 0)
        {
          first = run.First;
        }
        count += run.Count;
      }
      flush();
      tris.IBO->Release();
      drawn = true;
    }
  }
  if (!drawn)
  {
    this->Tessellating = false;
    this->Superclass::RenderPieceDraw(ren, act);
  }

  glEndQuery(GL_PRIMITIVES_GENERATED);
  this->LastDrawTessellated = drawn;
  this->LastDrawPosed = drawn && this->Posed;
}

void vtkTreeTessellationMapper::RenderPieceFinish(vtkRenderer* ren, vtkActor* act)
{
  if (this->TexturesActive)
  {
    this->TexturesActive = false;
    this->GPUTables->Deactivate(this->Posed);
  }
  this->Posed = false;
  this->Superclass::RenderPieceFinish(ren, act);
  if (this->PrimitivesQuery != 0)
  {
    this->PrimitivesQueryPending = true;
    this->PrimitivesQueryWindow = ren->GetRenderWindow();
  }
  this->Tessellating = false;
}

vtkIdType vtkTreeTessellationMapper::GetLastPrimitivesGenerated() const
{
  if (this->PrimitivesQueryPending && this->PrimitivesQueryWindow)
  {
    this->PrimitivesQueryWindow->MakeCurrent();
  }
  this->ReadPrimitivesQuery();
  return this->LastPrimitivesGenerated;
}

void vtkTreeTessellationMapper::ReadPrimitivesQuery() const
{
  if (!this->PrimitivesQueryPending)
  {
    return;
  }
  this->PrimitivesQueryPending = false;
  if (this->PrimitivesQuery == 0 || !this->PrimitivesQueryWindow)
  {
    return; // released with its window: the count is not known
  }
  GLuint generated = 0;
  glGetQueryObjectuiv(this->PrimitivesQuery, GL_QUERY_RESULT, &generated);
  this->LastPrimitivesGenerated = static_cast<vtkIdType>(generated);
}

//------------------------------------------------------------------------------
void vtkTreeTessellationMapper::ReplaceShaderNormal(std::map<vtkShader::Type, vtkShader*> shaders,
  vtkRenderer* ren,
  vtkActor* act)
{
  if (!this->Tessellating || this->PrimitiveInfo[this->LastBoundBO].LastLightComplexity <= 0)
  {
    this->Superclass::ReplaceShaderNormal(shaders, ren, act);
    return;
  }
  std::string fs = shaders[vtkShader::Fragment]->GetSource();
  treeremodel::ReplaceFragmentNormal(fs);
  shaders[vtkShader::Fragment]->SetSource(fs);
}

// Turns VTK's vertex/fragment pair for this mapper into the five-stage program:
// VTK's fragment stage (lighting, colour, property) is kept, the vertex stage is
// ours, and the evaluation stage writes exactly the varyings that the fragment
// stage reads.
bool vtkTreeTessellationMapper::BuildTessellationShaders(vtkOpenGLHelper& cellBO,
  vtkRenderer* ren,
  vtkActor* act)
{
  auto* renWin = static_cast<vtkOpenGLRenderWindow*>(ren->GetRenderWindow());
  std::map<vtkShader::Type, vtkShader*> shaders;
  vtkNew<vtkShader> vss, gss, fss;
  vss->SetType(vtkShader::Vertex);
  gss->SetType(vtkShader::Geometry);
  fss->SetType(vtkShader::Fragment);
  shaders[vtkShader::Vertex] = vss;
  shaders[vtkShader::Geometry] = gss;
  shaders[vtkShader::Fragment] = fss;
  this->BuildShaders(shaders, ren, act);

  auto fail = [this](const std::string& why)
  {
    vtkWarningMacro(<< why << ": drawing the base mesh from now on.");
    this->ProgramFailed = true; // not retried every frame; ReleaseGraphicsResources resets it
    return false;
  };
  treeremodel::TessellationSources sources;
  std::string why;
  if (!treeremodel::AssembleTessellationSources(
        gss->GetSource(), fss->GetSource(), this->GetShaderDefines(), sources, why))
  {
    return fail(why);
  }
  // Reuse the compiled program while the sources stay the same (parameter changes
  // only touch uniforms and buffers).
  if (!treeremodel::HoldsTessellationSources(this->Program, sources))
  {
    treeremodel::ReleaseTessellationProgram(this->Program, renWin);
    this->Program = treeremodel::NewTessellationProgram(sources);
  }
  vtkShaderProgram* program = this->Program;

  // The shader cache compiles (all five stages, TreeTessellationProgram.h) and binds it.
  vtkShaderProgram* ready = renWin->GetShaderCache()->ReadyShaderProgram(program);
  if (!ready)
  {
    return fail("The tessellation program did not compile or link (see the errors above)");
  }
  if (ready != cellBO.Program || ready->GetMTime() > cellBO.AttributeUpdateTime)
  {
    cellBO.Program = ready;
    cellBO.VAO->ReleaseGraphicsResources(); // attribute bindings belong to a program
  }
  cellBO.ShaderSourceTime.Modified();
  return true;
}

void vtkTreeTessellationMapper::UpdateShaders(vtkOpenGLHelper& cellBO,
  vtkRenderer* ren,
  vtkActor* act)
{
  const bool tessellate =
    this->Tessellating && &cellBO == &this->Primitives[vtkOpenGLPolyDataMapper::PrimitiveTris];
  const bool haveTessellated = this->Program && cellBO.Program == this->Program.Get();
  if (!tessellate)
  {
    if (haveTessellated)
    {
      cellBO.Program = nullptr; // forces VTK to build its own program again
    }
    this->Superclass::UpdateShaders(cellBO, ren, act);
    return;
  }

  auto* renWin = static_cast<vtkOpenGLRenderWindow*>(ren->GetRenderWindow());
  cellBO.VAO->Bind();
  this->LastBoundBO = &cellBO;
  // GetNeedToRebuildShaders also records the light complexity that
  // ReplaceShaderNormal reads, so it is asked first.
  const bool rebuild = this->GetNeedToRebuildShaders(cellBO, ren, act) || !haveTessellated;
  if (rebuild)
  {
    if (!this->BuildTessellationShaders(cellBO, ren, act))
    {
      cellBO.Program = nullptr;
      this->Tessellating = false;
      return;
    }
  }
  else
  {
    renWin->GetShaderCache()->ReadyShaderProgram(cellBO.Program);
    if (cellBO.Program->GetMTime() > cellBO.AttributeUpdateTime)
    {
      cellBO.VAO->ReleaseGraphicsResources();
    }
  }

  this->SetCustomUniforms(cellBO, act);
  this->SetMapperShaderParameters(cellBO, ren, act);
  this->SetPropertyShaderParameters(cellBO, ren, act);
  this->SetCameraShaderParameters(cellBO, ren, act);
  this->SetLightingShaderParameters(cellBO, ren, act);
  this->InvokeEvent(vtkCommand::UpdateShaderEvent, cellBO.Program);
}

void vtkTreeTessellationMapper::SetMapperShaderParameters(vtkOpenGLHelper& cellBO,
  vtkRenderer* ren,
  vtkActor* act)
{
  this->Superclass::SetMapperShaderParameters(cellBO, ren, act);
  if (!this->Tessellating || !this->Program || cellBO.Program != this->Program.Get())
  {
    return;
  }
  vtkShaderProgram* program = cellBO.Program;
  this->GPUTables->SetSamplers(program, this->Posed);
  program->SetUniformi("treeNumberOfLevels", this->Tables->NumberOfLevels);
  const treeremodel::refine::Parameters& p = this->Parameters;
  program->SetUniformi("treeWidthMode", p.WidthMode);
  // lengths, areas and distances in the tables' scaled units (see ModelScale)
  const treeremodel::TreeTableSummary& tables = *this->Tables;
  const double scale = tables.ModelScale;
  program->SetUniformf("treeModelScale", static_cast<float>(scale));
  program->SetUniformf("treeModelScaleInverse", static_cast<float>(1.0 / scale));
  program->SetUniformf("treeMaxFaceArea", static_cast<float>(tables.MaxFaceArea * scale * scale));
  program->SetUniformf("treeMaxTessellationLevel", static_cast<float>(p.MaxTessellationLevel));
  program->SetUniformf("treeRoundingLevel", static_cast<float>(p.RoundingLevel));
  program->SetUniformf(
    "treeMaxTessellationDistance", static_cast<float>(p.MaxDistance(tables.InputDiagonal) * scale));
  program->SetUniformf("treeTessellationStartDistance",
    static_cast<float>(p.StartDistance(tables.InputDiagonal) * scale));
  program->SetUniformf("treeMinimumWidthFraction", static_cast<float>(p.MinimumWidthFraction));
  program->SetUniformf("treeJunctionFalloff", static_cast<float>(p.JunctionFalloff));
  program->SetUniformf(
    "treeChildWeightExponent", static_cast<float>(p.ClampedChildWeightExponent()));
  program->SetUniformf("treeDisplacementScale", static_cast<float>(p.DisplacementScale));
  program->SetUniformf("treeDisplacementLevel", static_cast<float>(p.DisplacementLevel));
  program->SetUniformf("treeDisplacementBandLimit",
    static_cast<float>(std::min(std::max(p.DisplacementBandLimit,
                                  treeremodel::refine::Parameters::DisplacementBandLimitRange.Min),
      treeremodel::refine::Parameters::DisplacementBandLimitRange.Max)));
}

//------------------------------------------------------------------------------
void vtkTreeTessellationMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  if (this->Program)
  {
    treeremodel::ReleaseTessellationProgram(this->Program, win);
    this->Program = nullptr;
  }
  this->GPUTables->ReleaseGraphicsResources(win);
  if (this->PrimitivesQuery != 0 && win)
  {
    this->ReadPrimitivesQuery(); // its window's context is current here
    glDeleteQueries(1, &this->PrimitivesQuery);
  }
  this->PrimitivesQueryPending = false;
  this->PrimitivesQuery = 0;
  this->ProgramFailed = false;
  this->CheckedWindow = nullptr;
  this->Superclass::ReleaseGraphicsResources(win);
}

//------------------------------------------------------------------------------
void vtkTreeTessellationMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Tessellation: " << (this->Tessellation ? "On" : "Off") << "\n";
  treeremodel::PrintRefinementParameters(os, indent, this->Parameters);
  os << indent << "DisplacementMap: " << static_cast<void*>(this->DisplacementMap) << "\n";
  os << indent << "BonePoses: " << static_cast<void*>(this->BonePoses.Get()) << "\n";
  os << indent << "LastPrimitivesGenerated: " << this->LastPrimitivesGenerated << "\n";
}
