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
#include "vtkOpenGLBufferObject.h"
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
#include "vtkTreeTessellationProgram.h"
#include "vtkWindAnimator.h"
#include "vtk_glew.h"

#include "TreeArrayNames.h"
#include "TreeBufferTexture.h"
#include "TreeDataValidation.h"
#include "TreePolyDataState.h"
#include "TreeRefinement.h"
#include "TreeRefinementMath.h"
#include "TreeTableLayout.h"
#include "TreeTablePacker.h"

#include "vtkTreeTessellationTCS.h"
#include "vtkTreeTessellationTES.h"
#include "vtkTreeTessellationVS.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <sstream>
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

// Tessellation stages need GLSL 4.00; all five stages use it so that they link.
const char* const GLSLVersion = "#version 400 core\n";

const char* const SystemDeclarations = "#define highp\n"
                                       "#define mediump\n"
                                       "#define lowp\n"
                                       "#define texelFetchBuffer texelFetch\n"
                                       "#define texture1D texture\n"
                                       "#define texture2D texture\n"
                                       "#define texture3D texture\n";

// The fragment inputs that the evaluation stage knows how to feed, with the
// expression (in the evaluation stage's main) that gives each.
struct Varying
{
  const char* Type;
  const char* Name;
  const char* Value;
};
const Varying KnownVaryings[] = {
  { "vec4", "vertexVCVSOutput", "MCVCMatrix * position" },
  { "vec3", "normalVCVSOutput", "normalMatrix * n" },
  { "vec4", "vertexColorVSOutput", "b.x * colorTC[0] + b.y * colorTC[1] + b.z * colorTC[2]" },
  { "vec2", "tcoordVCVSOutput", "b.x * treeUV[0] + b.y * treeUV[1] + b.z * treeUV[2]" },
};

std::string Trim(const std::string& s)
{
  const auto first = s.find_first_not_of(" \t\r");
  if (first == std::string::npos)
  {
    return std::string();
  }
  const auto last = s.find_last_not_of(" \t\r");
  return s.substr(first, last - first + 1);
}

// The evaluation stage's declarations and assignments of the varyings that fragment
// source `fs` reads; false with the first input it cannot feed in `unknown`.
bool EvaluationOutputsFor(const std::string& fs,
  std::string& outDec,
  std::string& outImpl,
  std::string& unknown)
{
  std::istringstream lines(fs);
  std::string line;
  while (std::getline(lines, line))
  {
    const std::string l = Trim(line);
    if (l.compare(0, 3, "in ") != 0 && l.compare(0, 8, "flat in ") != 0)
    {
      continue;
    }
    bool known = false;
    for (const Varying& v : KnownVaryings)
    {
      if (l == std::string("in ") + v.Type + " " + v.Name + ";")
      {
        known = true;
        outDec += std::string("out ") + v.Type + " " + v.Name + ";\n";
        outImpl += std::string("  ") + v.Name + " = " + v.Value + ";\n";
      }
    }
    if (!known)
    {
      unknown = l;
      return false;
    }
  }
  return true;
}

// gl_FragData[i] becomes a declared output fragOutput<i>, as vtkOpenGLShaderCache does
// for core profiles; returns the number of outputs.
unsigned int DeclareFragmentOutputs(std::string& fs)
{
  unsigned int outputs = 0;
  std::string fragDecls;
  for (;; ++outputs)
  {
    const std::string from = "gl_FragData[" + std::to_string(outputs) + "]";
    const std::string to = "fragOutput" + std::to_string(outputs);
    if (!vtkShaderProgram::Substitute(fs, from, to))
    {
      break;
    }
    fragDecls += "out vec4 " + to + ";\n";
  }
  vtkShaderProgram::Substitute(fs, "//VTK::Output::Dec", fragDecls);
  return outputs;
}

// The bark map is shared with the CPU refinement (vtkTreeRefinement).
std::vector<float> BuildBarkMap(int size)
{
  return treeremodel::refine::BuildBarkMap(size);
}

vtkDataArray* CellArray(vtkPolyData* poly, const char* name)
{
  return poly->GetCellData()->GetArray(name);
}

vtkDataArray* FieldArray(vtkPolyData* poly, const char* name)
{
  return poly->GetFieldData() ? poly->GetFieldData()->GetArray(name) : nullptr;
}

// Texels that one buffer texture may hold in this context.
std::size_t MaxTexelsPerBuffer()
{
  GLint texels = 0;
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &texels);
  return texels > 0 ? static_cast<std::size_t>(texels) : 65536; // GL 3.1's minimum
}

// Whether each table fits one buffer texture of this context; else why not.
bool TablesFitBufferTextures(const treeremodel::TreeTableTexels& texels, std::string& why)
{
  const std::size_t maxTexels = MaxTexelsPerBuffer();
  constexpr std::size_t floatsPerTexel = treeremodel::tables::FloatsPerTexel;
  for (const auto& table : { std::make_pair("face", texels.Faces.size() / floatsPerTexel),
         std::make_pair("face-bone", texels.FaceBones.size() / floatsPerTexel),
         std::make_pair("bone", texels.Bones.size() / floatsPerTexel) })
  {
    if (table.second > maxTexels)
    {
      why = std::string("its ") + table.first + " table needs " + std::to_string(table.second) +
        " texels, more than this OpenGL's " + "GL_MAX_TEXTURE_BUFFER_SIZE of " +
        std::to_string(maxTexels);
      return false;
    }
  }
  return true;
}
}

//------------------------------------------------------------------------------
vtkTreeTessellationMapper::vtkTreeTessellationMapper()
{
  // The bones are model coordinates; the vertex buffer must stay in that frame.
  this->SetVBOShiftScaleMethod(vtkOpenGLVertexBufferObject::DISABLE_SHIFT_SCALE);
  this->Tables = std::make_unique<treeremodel::TreeTableSummary>();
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
  return this->UpdateTreeData(renWin);
}

//------------------------------------------------------------------------------
// The newest of what the face and bone tables are built from. Not the polydata's
// own MTime: vtkWindAnimator shallow-copies the same arrays into a new output every
// frame, and only the poses should go to the GPU again then.
vtkMTimeType vtkTreeTessellationMapper::TreeDataMTime(vtkPolyData* poly)
{
  vtkMTimeType newest = 0;
  auto see = [&newest](vtkObject* o)
  {
    if (o)
    {
      newest = std::max(newest, o->GetMTime());
    }
  };
  see(poly->GetPoints());
  see(poly->GetPolys());
  see(poly->GetVerts());
  see(poly->GetLines());
  see(poly->GetStrips());
  for (const char* name : treeremodel::TreeTableCellArrays)
  {
    see(CellArray(poly, name));
  }
  for (const char* name : treeremodel::TreeTableFieldArrays)
  {
    see(FieldArray(poly, name));
  }
  return newest;
}

// Face, face-bone and bone tables into buffer textures, once per input change.
bool vtkTreeTessellationMapper::UpdateTreeData(vtkOpenGLRenderWindow* renWin)
{
  vtkPolyData* poly = this->CurrentInput;
  if (poly == this->TreeDataInput && this->TreeDataTime > this->TreeDataMTime(poly))
  {
    return this->TreeDataValid;
  }
  this->TreeDataInput = poly;
  this->TreeDataTime.Modified();
  this->TreeDataValid = false;

  treeremodel::TreeTableSummary summary;
  treeremodel::TreeTableTexels texels;
  std::string why;
  if (!treeremodel::PackTreeTables(poly, PatchBatch, summary, texels, why) ||
    !TablesFitBufferTextures(texels, why))
  {
    if (!this->WarnedBadInput)
    {
      vtkWarningMacro(<< "Input cannot be tessellated (" << why << "): drawing the base mesh.");
      this->WarnedBadInput = true;
    }
    return false;
  }
  this->UploadTreeTables(renWin, texels);
  *this->Tables = std::move(summary);
  this->LevelDataTime = vtkTimeStamp(); // levels may have changed with the input
  this->PoseArray = nullptr;            // poses are checked against the new bone table
  this->PosePartial = false;
  this->TreeDataValid = true;
  return true;
}

void vtkTreeTessellationMapper::UploadTreeTables(vtkOpenGLRenderWindow* renWin,
  const treeremodel::TreeTableTexels& texels)
{
  ++this->TableUploads;
  treeremodel::UploadBufferTexture(this->FaceBuffer, this->FaceTexture, renWin, texels.Faces);
  treeremodel::UploadBufferTexture(
    this->FaceBoneBuffer, this->FaceBoneTexture, renWin, texels.FaceBones);
  treeremodel::UploadBufferTexture(this->BoneBuffer, this->BoneTexture, renWin, texels.Bones);
}

void vtkTreeTessellationMapper::UpdateLevelData(vtkOpenGLRenderWindow* renWin)
{
  if (this->LevelTexture && this->LevelDataTime > this->GetMTime() &&
    this->LevelDataTime > this->TreeDataTime)
  {
    return;
  }
  const int numLevels = this->Tables->NumberOfLevels;
  std::vector<double> cullDistances(static_cast<std::size_t>(numLevels));
  std::vector<double> weights(static_cast<std::size_t>(numLevels));
  for (int l = 0; l < numLevels; ++l)
  {
    cullDistances[static_cast<std::size_t>(l)] = this->GetLevelCullDistance(l);
    weights[static_cast<std::size_t>(l)] = this->Parameters.LevelWeight(l);
  }
  const std::vector<float> levels =
    treeremodel::PackLevelTable(cullDistances, weights, this->Tables->ModelScale);
  treeremodel::UploadBufferTexture(this->LevelBuffer, this->LevelTexture, renWin, levels);
  this->LevelDataTime.Modified();
}

// The bone poses (rows of [R | t], 3 texels per bone), when they change: the one
// upload per frame of an animation.
void vtkTreeTessellationMapper::UpdatePoseData(vtkOpenGLRenderWindow* renWin)
{
  vtkDataArray* poses = this->CurrentBonePoses(this->CurrentInput);
  this->Posed = false;
  if (!poses)
  {
    return;
  }
  if (this->PoseTexture && poses == this->PoseArray && poses->GetMTime() == this->PoseArrayMTime)
  {
    this->Posed = this->PoseValid;
    return;
  }
  this->PoseArray = poses;
  this->PoseArrayMTime = poses->GetMTime();
  const bool wasValid = this->PoseValid;
  this->PoseValid = false;
  std::string error;
  const int components = poses->GetNumberOfComponents();
  const int bones = this->Tables->NumberOfBones;
  const bool shaped = poses->GetNumberOfTuples() == bones && (components == 12 || components == 16);
  int listed = 0;
  const int* posedBones = shaped ? PosedBonesOf(poses, bones, listed) : nullptr;
  // The same posed bones as the full pack in the buffer: the others still hold the
  // identity there, so only the posed rows are packed, checked and sent.
  if (posedBones && this->PosePartial && wasValid && this->PoseTexture &&
    this->PoseTexels.size() ==
      static_cast<std::size_t>(treeremodel::tables::pose::Floats) * bones &&
    SameBones(this->PackedPosedBones, posedBones, listed))
  {
    if (treeremodel::PackPoseRows(
          poses, this->PackedPosedBones, this->Tables->ModelScale, this->PoseTexels))
    {
      treeremodel::UpdateBufferTextureRanges(this->PoseBuffer, this->PoseTexels, this->PoseRanges);
      this->LastUploadedPoses = this->PoseRangeBones;
      this->PoseDataTime.Modified();
      this->PoseValid = true;
      this->Posed = true;
      return;
    }
  }
  this->PosePartial = false;
  // Checked while packed (one pass over the poses of each frame); the full check only
  // words the warning.
  if (!shaped ||
    !treeremodel::PackPoseTable(
      poses, this->Tables->NumberOfBones, this->Tables->ModelScale, this->PoseTexels))
  {
    treeremodel::ValidateBonePoses(poses, this->Tables->NumberOfBones, error);
    if (!this->WarnedBadPoses)
    {
      vtkWarningMacro(<< "Bone poses ignored (" << error << "); drawing the rest pose.");
      this->WarnedBadPoses = true;
    }
    return;
  }
  treeremodel::UploadBufferTexture(this->PoseBuffer, this->PoseTexture, renWin, this->PoseTexels);
  this->LastUploadedPoses = bones;
  if (posedBones)
  {
    this->PackedPosedBones.assign(posedBones, posedBones + listed);
    this->PoseRanges = treeremodel::PoseRowRanges(posedBones, listed, this->PoseRangeBones);
    this->PosePartial = true;
  }
  this->PoseDataTime.Modified();
  this->PoseValid = true;
  this->Posed = true;
}

void vtkTreeTessellationMapper::UpdateDisplacementTexture(vtkOpenGLRenderWindow* renWin)
{
  const bool builtIn = this->DisplacementMap == nullptr;
  if (this->DisplacementTexture && builtIn == this->DisplacementIsBuiltIn &&
    (builtIn || this->DisplacementTime > this->DisplacementMap->GetMTime()))
  {
    return;
  }
  treeremodel::refine::DisplacementMap map;
  std::string error;
  if (!builtIn && !treeremodel::DisplacementMapFromImage(this->DisplacementMap, map, error))
  {
    vtkErrorMacro(<< error << "; using the built-in bark map.");
  }
  if (map.Values.empty())
  {
    map.Width = map.Height = 256;
    map.Values = BuildBarkMap(map.Width);
  }
  if (!this->DisplacementTexture)
  {
    this->DisplacementTexture = vtkSmartPointer<vtkTextureObject>::New();
  }
  this->DisplacementTexture->SetContext(renWin);
  this->DisplacementTexture->SetWrapS(vtkTextureObject::Repeat);
  this->DisplacementTexture->SetWrapT(vtkTextureObject::Repeat);
  this->DisplacementTexture->SetMinificationFilter(vtkTextureObject::Linear);
  this->DisplacementTexture->SetMagnificationFilter(vtkTextureObject::Linear);
  this->DisplacementTexture->Create2DFromRaw(static_cast<unsigned int>(map.Width),
    static_cast<unsigned int>(map.Height),
    1,
    VTK_FLOAT,
    map.Values.data());
  this->DisplacementIsBuiltIn = builtIn;
  this->DisplacementTime.Modified();
}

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
    this->UpdateLevelData(renWin);
    this->UpdateDisplacementTexture(renWin);
    this->UpdatePoseData(renWin);
    if (this->Posed)
    {
      this->PoseTexture->Activate();
    }
    this->FaceTexture->Activate();
    this->FaceBoneTexture->Activate();
    this->BoneTexture->Activate();
    this->LevelTexture->Activate();
    this->DisplacementTexture->Activate();
    this->TexturesActive = true;
  }
}

// Runs whose every face the control stage would cull (its level has a cull distance
// and every face centroid's eye-space distance exceeds it): the nearest point of the
// run's centroid sphere, in eye coordinates, is beyond the cull distance. Conservative,
// so the primitive count is the same as without it. One flag per run.
std::vector<char> vtkTreeTessellationMapper::CulledRuns(vtkRenderer* ren, vtkActor* act)
{
  std::vector<char> culled(this->Tables->Runs.size(), 0);
  if (this->Parameters.LevelCullDistances.empty())
  {
    return culled;
  }
  vtkNew<vtkMatrix4x4> modelView;
  vtkMatrix4x4::Multiply4x4(
    ren->GetActiveCamera()->GetModelViewTransformMatrix(), act->GetMatrix(), modelView);
  double scale = 0.0; // largest stretch of the model-to-eye matrix
  for (int j = 0; j < 3; ++j)
  {
    double column = 0.0;
    for (int i = 0; i < 3; ++i)
    {
      column += modelView->GetElement(i, j) * modelView->GetElement(i, j);
    }
    scale = std::max(scale, std::sqrt(column));
  }
  for (std::size_t r = 0; r < this->Tables->Runs.size(); ++r)
  {
    const treeremodel::PatchRun& run = this->Tables->Runs[r];
    const double cull = this->GetLevelCullDistance(run.Level);
    if (cull <= 0.0)
    {
      continue;
    }
    const double c[4] = { run.Centre[0], run.Centre[1], run.Centre[2], 1.0 };
    double e[4];
    modelView->MultiplyPoint(c, e);
    const double nearest = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) - scale * run.Radius;
    // a margin for the float arithmetic of the control stage
    culled[r] = nearest > cull * (1.0 + 1e-4) ? 1 : 0;
  }
  return culled;
}

namespace
{
// Leaves are culled with their bone's level at their attach point, which lies on the
// bone: spheres around runs of a branch's bones (at most 16) cover them. Five values a
// sphere: level, centre, radius.
std::vector<double> BoneRunSpheres(vtkPolyData* input, int numLevels)
{
  std::vector<double> spheres;
  vtkDataArray* start = FieldArray(input, treeremodel::arrays::BoneStart);
  vtkDataArray* end = FieldArray(input, treeremodel::arrays::BoneEnd);
  vtkDataArray* level = FieldArray(input, treeremodel::arrays::BoneLevel);
  vtkDataArray* branch = FieldArray(input, treeremodel::arrays::BoneBranch);
  const vtkIdType n = start && end && level
    ? std::min({ start->GetNumberOfTuples(), end->GetNumberOfTuples(), level->GetNumberOfTuples() })
    : 0;
  double box[6] = { 0, 0, 0, 0, 0, 0 };
  int runLevel = -1, runLength = 0;
  double runBranch = 0.0;
  auto flush = [&]()
  {
    if (runLength > 0)
    {
      double r2 = 0.0;
      spheres.push_back(runLevel);
      for (int i = 0; i < 3; ++i)
      {
        spheres.push_back(0.5 * (box[2 * i] + box[2 * i + 1]));
        r2 += 0.25 * (box[2 * i + 1] - box[2 * i]) * (box[2 * i + 1] - box[2 * i]);
      }
      spheres.push_back(std::sqrt(r2));
    }
    runLength = 0;
  };
  for (vtkIdType b = 0; b < n; ++b)
  {
    const int l = std::min(std::max(static_cast<int>(level->GetComponent(b, 0)), 0), numLevels - 1);
    const double br = branch && b < branch->GetNumberOfTuples() ? branch->GetComponent(b, 0) : 0.0;
    if (runLength == 32 || l != runLevel || br != runBranch)
    {
      flush();
    }
    runLevel = l;
    runBranch = br;
    for (vtkDataArray* ends : { start, end })
    {
      double p[3];
      ends->GetTuple(b, p);
      for (int i = 0; i < 3; ++i)
      {
        box[2 * i] = runLength ? std::min(box[2 * i], p[i]) : p[i];
        box[2 * i + 1] = runLength ? std::max(box[2 * i + 1], p[i]) : p[i];
      }
      ++runLength;
    }
  }
  flush();
  return spheres;
}

// Per level, a sphere (centre, radius) about its patch runs and bone spheres: the middle of
// their centres, and a radius that holds them all.
std::vector<double> LevelSpheresOf(const std::vector<treeremodel::PatchRun>& runs,
  const std::vector<double>& boneSpheres,
  int numLevels)
{
  std::vector<double> levelBox(6 * static_cast<std::size_t>(numLevels), 0.0);
  std::vector<char> seen(static_cast<std::size_t>(numLevels), 0);
  auto each = [&](const auto& visit)
  {
    for (const treeremodel::PatchRun& run : runs)
    {
      visit(run.Level, run.Centre, run.Radius);
    }
    for (std::size_t i = 0; i + 5 <= boneSpheres.size(); i += 5)
    {
      visit(static_cast<int>(boneSpheres[i]), &boneSpheres[i + 1], boneSpheres[i + 4]);
    }
  };
  each(
    [&](int l, const double* c, double)
    {
      if (l < 0 || l >= numLevels)
      {
        return;
      }
      double* b = &levelBox[6 * static_cast<std::size_t>(l)];
      for (int i = 0; i < 3; ++i)
      {
        b[2 * i] = seen[l] ? std::min(b[2 * i], c[i]) : c[i];
        b[2 * i + 1] = seen[l] ? std::max(b[2 * i + 1], c[i]) : c[i];
      }
      seen[l] = 1;
    });
  std::vector<double> spheres(4 * static_cast<std::size_t>(numLevels), 0.0);
  for (int l = 0; l < numLevels; ++l)
  {
    for (int i = 0; i < 3; ++i)
    {
      spheres[4 * l + i] = 0.5 * (levelBox[6 * l + 2 * i] + levelBox[6 * l + 2 * i + 1]);
    }
  }
  each(
    [&](int l, const double* c, double r)
    {
      if (l < 0 || l >= numLevels)
      {
        return;
      }
      double* sphere = &spheres[4 * static_cast<std::size_t>(l)];
      const double d = std::sqrt((c[0] - sphere[0]) * (c[0] - sphere[0]) +
        (c[1] - sphere[1]) * (c[1] - sphere[1]) + (c[2] - sphere[2]) * (c[2] - sphere[2]));
      sphere[3] = std::max(sphere[3], (d + r) * (1.0 + 1e-9));
    });
  return spheres;
}

// The largest stretch of the linear part (its largest column norm), as CulledRuns takes it.
double LargestColumnNorm(vtkMatrix4x4* m)
{
  double scale = 0.0;
  for (int j = 0; j < 3; ++j)
  {
    double column = 0.0;
    for (int i = 0; i < 3; ++i)
    {
      column += m->GetElement(i, j) * m->GetElement(i, j);
    }
    scale = std::max(scale, std::sqrt(column));
  }
  return scale;
}

// Per level, whether its whole sphere is beyond its cull distance (`cullOf(level)`) by more
// than the rounding of the per-element tests, so that none of its elements is within it (the
// Frobenius norm of the linear part bounds every stretch). Level 0 is never away.
template<typename CullOf>
std::vector<char> LevelsAway(const std::vector<double>& levelSpheres,
  int numLevels,
  vtkMatrix4x4* modelView,
  CullOf cullOf)
{
  double frobenius = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      frobenius += modelView->GetElement(i, j) * modelView->GetElement(i, j);
    }
  }
  frobenius = std::sqrt(frobenius);
  std::vector<char> away(static_cast<std::size_t>(numLevels), 0);
  for (int l = 1; l < numLevels && 4 * static_cast<std::size_t>(l) + 4 <= levelSpheres.size(); ++l)
  {
    const double cull = cullOf(l);
    const double* sphere = &levelSpheres[4 * static_cast<std::size_t>(l)];
    const double c[4] = { sphere[0], sphere[1], sphere[2], 1.0 };
    double e[4];
    modelView->MultiplyPoint(c, e);
    const double centre = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    const double reach = frobenius * sphere[3];
    away[l] = cull > 0.0 && centre - reach > cull * (1.0 + 1e-4) + 1e-9 * (centre + reach) ? 1 : 0;
  }
  return away;
}
}

int vtkTreeTessellationMapper::GetDeepestDrawnLevel(vtkRenderer* ren, vtkActor* act)
{
  vtkPolyData* input = this->GetInput();
  if (!ren || !act || !ren->GetActiveCamera() || !input || !this->Tessellation ||
    !this->LastDrawTessellated || !this->TreeDataValid || input != this->TreeDataInput ||
    !(this->TreeDataTime > this->TreeDataMTime(input)))
  {
    return -1;
  }
  const int numLevels = this->Tables->NumberOfLevels;
  if (this->BoneSpheresTime != this->TreeDataTime.GetMTime())
  {
    this->BoneSpheres = BoneRunSpheres(input, numLevels);
    this->BoneSpheresTime = this->TreeDataTime.GetMTime();
    this->LevelSpheres = LevelSpheresOf(this->Tables->Runs, this->BoneSpheres, numLevels);
  }
  vtkNew<vtkMatrix4x4> modelView;
  vtkMatrix4x4::Multiply4x4(
    ren->GetActiveCamera()->GetModelViewTransformMatrix(), act->GetMatrix(), modelView);
  const double scale = LargestColumnNorm(modelView);
  // within the cull distance of `level`, seen as a sphere; the margin is CulledRuns'
  auto reaches = [&](int level, const double centre[3], double radius)
  {
    const double cull = this->GetLevelCullDistance(level);
    if (cull <= 0.0)
    {
      return true;
    }
    const double c[4] = { centre[0], centre[1], centre[2], 1.0 };
    double e[4];
    modelView->MultiplyPoint(c, e);
    const double nearest = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]) - scale * radius;
    return !(nearest > cull * (1.0 + 1e-4));
  };
  const std::vector<char> away = LevelsAway(this->LevelSpheres,
    numLevels,
    modelView,
    [this](int l) { return this->GetLevelCullDistance(l); });
  auto skipped = [&](int l) { return l >= 0 && l < numLevels && away[l]; };
  int deepest = 0;
  for (const treeremodel::PatchRun& run : this->Tables->Runs)
  {
    if (run.Level > deepest && !skipped(run.Level) && reaches(run.Level, run.Centre, run.Radius))
    {
      deepest = run.Level;
    }
  }
  for (std::size_t i = 0; i + 5 <= this->BoneSpheres.size(); i += 5)
  {
    const double* sphere = &this->BoneSpheres[i];
    const int l = static_cast<int>(sphere[0]);
    if (l > deepest && !skipped(l) && reaches(l, sphere + 1, sphere[4]))
    {
      deepest = l;
    }
  }
  return deepest;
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
    for (vtkTextureObject* t : { this->FaceTexture.Get(),
           this->FaceBoneTexture.Get(),
           this->BoneTexture.Get(),
           this->LevelTexture.Get(),
           this->DisplacementTexture.Get() })
    {
      t->Deactivate();
    }
    if (this->Posed)
    {
      this->PoseTexture->Deactivate();
    }
  }
  this->Posed = false;
  this->Superclass::RenderPieceFinish(ren, act);
  if (this->PrimitivesQuery != 0)
  {
    GLuint generated = 0;
    glGetQueryObjectuiv(this->PrimitivesQuery, GL_QUERY_RESULT, &generated);
    this->LastPrimitivesGenerated = static_cast<vtkIdType>(generated);
  }
  this->Tessellating = false;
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
  // The refined surface's normal comes from the evaluation stage; the base mesh's
  // normals (if any) describe the unrefined facets and are not used.
  std::string fs = shaders[vtkShader::Fragment]->GetSource();
  vtkShaderProgram::Substitute(fs,
    "//VTK::Normal::Dec",
    "//VTK::Normal::Dec\n"
    "uniform mat3 normalMatrix;\n"
    "in vec3 normalVCVSOutput;");
  vtkShaderProgram::Substitute(fs,
    "//VTK::Normal::Impl",
    "vec3 normalVCVSOutput = normalize(normalVCVSOutput);\n"
    "  if (gl_FrontFacing == false) { normalVCVSOutput = -normalVCVSOutput; }\n"
    "//VTK::Normal::Impl");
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
  if (!Trim(gss->GetSource()).empty())
  {
    return fail("VTK asked for a geometry stage, which the tessellated path does not have");
  }

  // The fragment inputs: each must be one that the evaluation stage can produce.
  std::string fs = fss->GetSource();
  std::string outDec, outImpl, unknown;
  if (!EvaluationOutputsFor(fs, outDec, outImpl, unknown))
  {
    return fail("The fragment stage reads '" + unknown + "', which tessellation cannot provide");
  }
  // Cell data (colours, picking ids) is indexed by the base face: the patch id.
  const bool primitiveId = vtkShaderProgram::Substitute(fs, "gl_PrimitiveID", "treePrimitiveId");
  if (primitiveId)
  {
    outDec += "flat out int treePrimitiveId;\n";
    outImpl += "  treePrimitiveId = treePrimitiveBase + gl_PrimitiveID;\n";
  }

  // What vtkOpenGLShaderCache would do for the version and outputs, at GLSL 4.00.
  const unsigned int outputs = DeclareFragmentOutputs(fs);
  const std::string header = std::string(GLSLVersion) + SystemDeclarations;
  // the table layout, for the stages that read the tables
  const std::string tableHeader =
    header + treeremodel::tables::TableLayoutGLSLDefines() + this->GetShaderDefines();
  vtkShaderProgram::Substitute(fs,
    "//VTK::System::Dec",
    header + "#define varying in\n" + (primitiveId ? "flat in int treePrimitiveId;\n" : ""));

  std::string vs = vtkTreeTessellationVS;
  std::string tcs = vtkTreeTessellationTCS;
  std::string tes = vtkTreeTessellationTES;
  vtkShaderProgram::Substitute(vs, "//VTK::System::Dec", header + this->GetShaderDefines());
  vtkShaderProgram::Substitute(tcs, "//VTK::System::Dec", tableHeader);
  vtkShaderProgram::Substitute(tes, "//VTK::System::Dec", tableHeader);
  vtkShaderProgram::Substitute(tes, "//TREE::Output::Dec", outDec);
  vtkShaderProgram::Substitute(tes, "//TREE::Output::Impl", outImpl);

  // Reuse the compiled program while the sources stay the same (parameter changes
  // only touch uniforms and buffers).
  vtkTreeTessellationProgram* program = this->Program;
  if (!program || program->GetVertexShader()->GetSource() != vs ||
    program->GetFragmentShader()->GetSource() != fs || program->GetTessControlSource() != tcs ||
    program->GetTessEvaluationSource() != tes)
  {
    if (program)
    {
      program->ReleaseGraphicsResources(renWin);
    }
    this->Program = vtkSmartPointer<vtkTreeTessellationProgram>::New();
    program = this->Program;
    program->GetVertexShader()->SetSource(vs);
    program->GetFragmentShader()->SetSource(fs);
    program->SetTessControlSource(tcs);
    program->SetTessEvaluationSource(tes);
    program->SetNumberOfOutputs(outputs);
  }

  // The shader cache compiles (through our CompileShader) and binds it.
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
  program->SetUniformi("treeFaces", this->FaceTexture->GetTextureUnit());
  program->SetUniformi("treeFaceBones", this->FaceBoneTexture->GetTextureUnit());
  program->SetUniformi("treeBones", this->BoneTexture->GetTextureUnit());
  program->SetUniformi("treeLevels", this->LevelTexture->GetTextureUnit());
  program->SetUniformi("treeDisplacement", this->DisplacementTexture->GetTextureUnit());
  // Unposed, the sampler still needs a buffer texture's unit: two sampler types on
  // one unit make the draw invalid even where the shader never samples.
  program->SetUniformi("treeBonePoses",
    this->Posed ? this->PoseTexture->GetTextureUnit() : this->BoneTexture->GetTextureUnit());
  program->SetUniformi("treePosed", this->Posed ? 1 : 0);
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
  program->SetUniformf("treeDisplacementScale", static_cast<float>(p.DisplacementScale));
  program->SetUniformf("treeDisplacementLevel", static_cast<float>(p.DisplacementLevel));
}

//------------------------------------------------------------------------------
void vtkTreeTessellationMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  if (this->Program)
  {
    this->Program->ReleaseGraphicsResources(win);
    this->Program = nullptr;
  }
  for (auto* texture : { &this->FaceTexture,
         &this->FaceBoneTexture,
         &this->BoneTexture,
         &this->LevelTexture,
         &this->DisplacementTexture,
         &this->PoseTexture })
  {
    if (*texture)
    {
      (*texture)->ReleaseGraphicsResources(win);
      *texture = nullptr;
    }
  }
  for (auto* buffer : { &this->FaceBuffer,
         &this->FaceBoneBuffer,
         &this->BoneBuffer,
         &this->LevelBuffer,
         &this->PoseBuffer })
  {
    if (*buffer)
    {
      (*buffer)->ReleaseGraphicsResources();
      *buffer = nullptr;
    }
  }
  if (this->PrimitivesQuery != 0 && win)
  {
    glDeleteQueries(1, &this->PrimitivesQuery);
  }
  this->PrimitivesQuery = 0;
  this->ProgramFailed = false;
  this->TreeDataInput = nullptr; // uploads again on the next render
  this->PoseArray = nullptr;
  this->PosePartial = false;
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
