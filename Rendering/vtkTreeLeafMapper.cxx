// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeLeafMapper.h"
#include "TreeArrayNames.h"
#include "TreePolyDataState.h"
#include "TreePoseUpload.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLHelper.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLVertexBufferObject.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkProperty.h"
#include "vtkRenderer.h"
#include "vtkShader.h"
#include "vtkShaderProgram.h"
#include "vtkShaderProperty.h"
#include "vtkTexture.h"
#include "vtkTextureObject.h"
#include "vtkTreeTessellationMapper.h"
#include "vtkUnsignedCharArray.h"

#include "LeafAttachment.h"
#include "TreeDataValidation.h"
#include "TreeRunCulling.h"

#include <glm/vec3.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(vtkTreeLeafMapper);

namespace
{
// Declarations before main(); the skin at the start of main(). The pose of bone b is the
// rows of [R | t] in texels 3b .. 3b + 2 (vtkTreeTessellationMapper's layout, unscaled).
const char* SkinDeclarations = R"(
uniform samplerBuffer leafPoses;
uniform int leafPosed;
uniform float leafPoseScale; // the pose table's translations are in units of 1 / this
in vec4 leafBoneIds;
in vec4 leafBoneWeights;
// Level of detail: the leaf's rest attach point and rank, its level's cull distance (0: none);
// the eye in model coordinates, model-to-world scale and the thinning
// (treeremodel::LeafCardScale, the same sums).
in vec4 leafLOD;
in float leafCullDistance;
uniform vec3 leafEyeMC;
uniform float leafToWorld;
uniform int leafThinning;
uniform float leafThinStart;
uniform float leafThinExponent;
uniform float leafThinMinimum;
uniform float leafThinFade;
#ifdef TREE_LEAF_INSTANCED
// Per drawn instance, 5 texels from (leafInstanceBase + gl_InstanceID) * 5: rows 0-2 of its
// placement, (the eye in the source's coordinates, model-to-world scale), (first bone of its
// poses, flutter phase). Per point: flutter axis and the leaf's phase.
uniform samplerBuffer leafInstances;
uniform int leafInstanceBase;
in vec4 leafFlutter;
uniform float leafFlutterAngle; // min(1, amplitude x strength); 0: no flutter
uniform float leafFlutterTurn;  // 2 pi frequency time, modulo 2 pi
vec3 leafRotate(vec3 v, vec3 k, float a)
{
  float c = cos(a), s = sin(a);
  return v * c + cross(k, v) * s + k * dot(k, v) * (1.0 - c);
}
#endif
float leafCardScale(float rank, float d)
{
  if (leafThinning == 0 || d <= leafThinStart)
  {
    return 1.0;
  }
  float f = clamp(pow(leafThinStart / d, leafThinExponent), leafThinMinimum, 1.0);
  float a = f;
  float b = f * (1.0 + leafThinFade);
  float meanSquare = 1.0;
  if (b <= 1.0)
  {
    meanSquare = a + (b - a) / 3.0;
  }
  else if (a < 1.0)
  {
    float cut = (b - 1.0) / (b - a);
    meanSquare = a + (b - a) / 3.0 * (1.0 - cut * cut * cut);
  }
  float fade = rank <= a ? 1.0 : (rank >= b ? 0.0 : (b - rank) / (b - a));
  return fade / sqrt(meanSquare);
}
vec3 leafApply(int b, vec3 p)
{
  vec4 r0 = texelFetch(leafPoses, 3 * b);
  vec4 r1 = texelFetch(leafPoses, 3 * b + 1);
  vec4 r2 = texelFetch(leafPoses, 3 * b + 2);
  return vec3(dot(r0.xyz, p), dot(r1.xyz, p), dot(r2.xyz, p)) +
    leafPoseScale * vec3(r0.w, r1.w, r2.w);
}
vec3 leafTurn(int b, vec3 n)
{
  return vec3(dot(texelFetch(leafPoses, 3 * b).xyz, n), dot(texelFetch(leafPoses, 3 * b + 1).xyz, n),
    dot(texelFetch(leafPoses, 3 * b + 2).xyz, n));
}
)";

std::string SkinCode(bool normals)
{
  std::string code = R"(
#ifdef TREE_LEAF_INSTANCED
  // the record's layout: TREE_LEAF_INSTANCE_* (treeremodel::leafinstance, TreeTablePacker.h)
  int leafRecord = TREE_LEAF_INSTANCE_TEXELS * (leafInstanceBase + gl_InstanceID);
  vec4 leafRow0 = texelFetch(leafInstances, leafRecord + TREE_LEAF_INSTANCE_ROWS);
  vec4 leafRow1 = texelFetch(leafInstances, leafRecord + TREE_LEAF_INSTANCE_ROWS + 1);
  vec4 leafRow2 = texelFetch(leafInstances, leafRecord + TREE_LEAF_INSTANCE_ROWS + 2);
  vec3 leafEyeHere = texelFetch(leafInstances, leafRecord + TREE_LEAF_INSTANCE_EYE).xyz;
  float leafScaleToWorld = texelFetch(leafInstances,
    leafRecord + TREE_LEAF_INSTANCE_TO_WORLD_TEXEL)[TREE_LEAF_INSTANCE_TO_WORLD_COMPONENT];
  int leafPoseBase = int(texelFetch(leafInstances,
    leafRecord + TREE_LEAF_INSTANCE_POSE_BASE_TEXEL)[TREE_LEAF_INSTANCE_POSE_BASE_COMPONENT] + 0.5);
  float leafPhase = texelFetch(leafInstances,
    leafRecord + TREE_LEAF_INSTANCE_FLUTTER_PHASE_TEXEL)[TREE_LEAF_INSTANCE_FLUTTER_PHASE_COMPONENT];
#else
  vec3 leafEyeHere = leafEyeMC;
  float leafScaleToWorld = leafToWorld;
  int leafPoseBase = 0;
#endif
  // The card scaled about its attach point (0: culled with its twig, or thinned away).
  float leafDistance = leafScaleToWorld * distance(leafEyeHere, leafLOD.xyz);
  float leafScale = (leafCullDistance > 0.0 && leafDistance > leafCullDistance)
    ? 0.0 : leafCardScale(leafLOD.w, leafDistance);
  vec3 leafRestMC = vertexMC.xyz / vertexMC.w;
  NORMAL_REST
#ifdef TREE_LEAF_INSTANCED
  // vtkLeafFlutter's turn about the attach point, with the instance's phase
  if (leafFlutterAngle > 0.0 && dot(leafFlutter.xyz, leafFlutter.xyz) > 0.0)
  {
    float leafAngle = leafFlutterAngle * sin(leafFlutterTurn + leafFlutter.w + leafPhase);
    leafRestMC = leafLOD.xyz + leafRotate(leafRestMC - leafLOD.xyz, leafFlutter.xyz, leafAngle);
    NORMAL_FLUTTER
  }
#endif
  leafRestMC = leafLOD.xyz + leafScale * (leafRestMC - leafLOD.xyz);
  vec4 leafSkinnedMC = vec4(leafRestMC, 1.0);
  if (leafPosed == 1)
  {
    vec3 p = vec3(0.0);
    vec3 n = vec3(0.0);
    float sum = 0.0;
    for (int k = 0; k < 4; ++k)
    {
      float w = leafBoneWeights[k];
      if (leafBoneIds[k] >= 0.0 && w > 0.0)
      {
        int b = leafPoseBase + int(leafBoneIds[k] + 0.5);
        p += w * leafApply(b, leafRestMC);
        NORMAL_SKIN
        sum += w;
      }
    }
    if (sum > 0.0)
    {
      leafSkinnedMC = vec4(p / sum, 1.0);
      NORMAL_SET
    }
  }
#ifdef TREE_LEAF_INSTANCED
  // the instance's placement (a rotation, a uniform scale and a translation)
  leafSkinnedMC = vec4(dot(leafRow0, leafSkinnedMC), dot(leafRow1, leafSkinnedMC),
    dot(leafRow2, leafSkinnedMC), 1.0);
  NORMAL_PLACE
#endif
)";
  auto put = [&](const std::string& tag, const std::string& text)
  { code.replace(code.find(tag), tag.size(), text); };
  put("NORMAL_REST", normals ? "vec3 leafSkinnedNormal = normalMC;" : "");
  put("NORMAL_FLUTTER",
    normals ? "leafSkinnedNormal = leafRotate(leafSkinnedNormal, leafFlutter.xyz, leafAngle);"
            : "");
  put("NORMAL_SKIN", normals ? "n += w * leafTurn(b, leafSkinnedNormal);" : "");
  put("NORMAL_SET",
    normals ? "leafSkinnedNormal = length(n) > 0.0 ? normalize(n) : leafSkinnedNormal;" : "");
  put("NORMAL_PLACE",
    normals ? "leafSkinnedNormal = normalize(vec3(dot(leafRow0.xyz, leafSkinnedNormal), "
              "dot(leafRow1.xyz, leafSkinnedNormal), dot(leafRow2.xyz, leafSkinnedNormal)));"
            : "");
  return code;
}

/// Leaf `leaf`'s flutter axis (unit `LeafAcross` of cell c, zero where it has none) and phase
/// for `seed` into `out`. The phase is that of treeremodel::FlutterPoint, read back through
/// it (its hash is private to Core): the angle is sin(phase) at frequency 0 and cos(phase) a
/// quarter period later, at amplitude 1.
void FlutterOf(vtkDataArray* across, vtkIdType c, int leaf, unsigned int seed, double out[4])
{
  double k[3];
  across->GetTuple(c, k);
  const double length = std::sqrt(k[0] * k[0] + k[1] * k[1] + k[2] * k[2]);
  if (!(length > 0.0) || !std::isfinite(length))
  {
    return;
  }
  treeremodel::LeafFlutterOptions options;
  options.Amplitude = 1.0;
  options.Seed = seed;
  const glm::dvec3 x(1.0, 0.0, 0.0), z(0.0, 0.0, 1.0);
  options.Frequency = 0.0;
  const glm::dvec3 a = treeremodel::FlutterDirection(x, leaf, z, 0.0, 1.0, options);
  options.Frequency = 0.25;
  const glm::dvec3 b = treeremodel::FlutterDirection(x, leaf, z, 1.0, 1.0, options);
  out[0] = k[0] / length;
  out[1] = k[1] / length;
  out[2] = k[2] / length;
  out[3] = std::atan2(std::atan2(a.y, a.x), std::atan2(b.y, b.x));
}

/// Replaces every `from` in `text` by `to`; the count replaced.
int ReplaceAll(std::string& text, const std::string& from, const std::string& to)
{
  int count = 0;
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
  {
    text.replace(at, from.size(), to);
    ++count;
  }
  return count;
}
} // namespace

//------------------------------------------------------------------------------
vtkTreeLeafMapper::vtkTreeLeafMapper()
  : Poses(std::make_unique<treeremodel::PoseUpload>())
{
  // The poses act on model coordinates: the vertex buffer must stay in that frame.
  this->SetVBOShiftScaleMethod(vtkOpenGLVertexBufferObject::DISABLE_SHIFT_SCALE);
  this->MapDataArrayToVertexAttribute(
    "leafBoneIds", treeremodel::arrays::BoneIds, vtkDataObject::FIELD_ASSOCIATION_POINTS, -1);
  this->MapDataArrayToVertexAttribute("leafBoneWeights",
    treeremodel::arrays::BoneWeights,
    vtkDataObject::FIELD_ASSOCIATION_POINTS,
    -1);
  this->MapDataArrayToVertexAttribute(
    "leafLOD", "LeafLOD", vtkDataObject::FIELD_ASSOCIATION_POINTS, -1);
  this->MapDataArrayToVertexAttribute(
    "leafCullDistance", "LeafCullDistance", vtkDataObject::FIELD_ASSOCIATION_POINTS, -1);
}

vtkTreeLeafMapper::~vtkTreeLeafMapper() = default;

vtkIdType vtkTreeLeafMapper::GetLastUploadedPoses() const
{
  return this->Poses->GetLastUploadedPoses();
}

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::UpdatePoses(vtkRenderer* ren)
{
  vtkPolyData* input = this->GetInput();
  vtkDataArray* poses =
    input ? input->GetFieldData()->GetArray(treeremodel::arrays::BonePose) : nullptr;
  if (this->Poses->GetTexture() && poses == this->PoseArray &&
    (!poses || poses->GetMTime() == this->PoseArrayMTime) && input &&
    input->GetMTime() == this->InputMTime)
  {
    return; // as last time
  }
  this->PoseArray = poses;
  this->PoseArrayMTime = poses ? poses->GetMTime() : 0;
  this->InputMTime = input ? input->GetMTime() : 0;
  this->Posed = false;
  auto* renWin = static_cast<vtkOpenGLRenderWindow*>(ren->GetRenderWindow());
  vtkDataArray* start =
    input ? input->GetFieldData()->GetArray(treeremodel::arrays::BoneStart) : nullptr;
  std::string error;
  // The points and their bones are checked when they change (a flutter moves the points
  // every frame, not their bones); the poses while they are packed.
  bool valid = poses && start;
  if (valid)
  {
    std::vector<std::uintptr_t> pointsState;
    treeremodel::AppendObjectState(pointsState, input->GetPoints());
    if (pointsState != this->CheckedPointsState)
    {
      this->CheckedPointsState = std::move(pointsState);
      this->CheckedPointsError.clear();
      treeremodel::ValidateRemodelledTree(input, treeremodel::TreePoints, this->CheckedPointsError);
    }
    std::vector<std::uintptr_t> bonesState;
    for (vtkObject* o :
      { static_cast<vtkObject*>(input->GetPointData()->GetArray(treeremodel::arrays::BoneIds)),
        static_cast<vtkObject*>(input->GetPointData()->GetArray(treeremodel::arrays::BoneWeights)),
        static_cast<vtkObject*>(start),
        static_cast<vtkObject*>(input->GetFieldData()->GetArray(treeremodel::arrays::BoneEnd)) })
    {
      treeremodel::AppendObjectState(bonesState, o);
    }
    bonesState.push_back(static_cast<std::uintptr_t>(input->GetNumberOfPoints()));
    if (bonesState != this->CheckedBonesState)
    {
      this->CheckedBonesState = std::move(bonesState);
      this->CheckedBonesError.clear();
      this->Poses->ForgetPartial();
      treeremodel::ValidateRemodelledTree(
        input, treeremodel::TreePointBones, this->CheckedBonesError);
    }
    error = this->CheckedPointsError.empty() ? this->CheckedBonesError : this->CheckedPointsError;
    valid = error.empty();
  }
  const vtkIdType bones = start ? start->GetNumberOfTuples() : 0;
  // the leaves' poses act on model coordinates: a scale of 1
  if (valid && this->Poses->Update(renWin, poses, static_cast<int>(bones), 1.0))
  {
    this->Posed = bones > 0;
    return;
  }
  if (poses && error.empty())
  {
    // the whole check words the warning
    treeremodel::ValidateRemodelledTree(input,
      treeremodel::TreePoints | treeremodel::TreePointBones | treeremodel::TreeBonePose,
      error);
  }
  if (poses && !this->Warned)
  {
    vtkWarningMacro(<< "Leaves drawn in the rest pose: " << error << ".");
    this->Warned = true;
  }
  // A sampler needs a texture: one identity pose, unused (leafPosed is 0).
  this->Poses->UploadIdentity(renWin);
}

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::SetLevelCullDistance(int level, double distance)
{
  const auto found = this->CullDistances.find(level);
  if (distance > 0.0 && (found == this->CullDistances.end() || found->second != distance))
  {
    this->CullDistances[level] = distance;
  }
  else if (distance <= 0.0 && found != this->CullDistances.end())
  {
    this->CullDistances.erase(found);
  }
  else
  {
    return;
  }
  this->CullTime.Modified();
  this->Modified();
}

double vtkTreeLeafMapper::GetLevelCullDistance(int level) const
{
  const auto found = this->CullDistances.find(level);
  return found == this->CullDistances.end() ? 0.0 : found->second;
}

void vtkTreeLeafMapper::RemoveAllLevelCullDistances()
{
  if (!this->CullDistances.empty())
  {
    this->CullDistances.clear();
    this->CullTime.Modified();
    this->Modified();
  }
}

void vtkTreeLeafMapper::CopyLevelCullDistances(vtkTreeTessellationMapper* bark)
{
  std::map<int, double> distances;
  for (int level = 0; bark && level < 64; ++level)
  {
    const double d = bark->GetLevelCullDistance(level);
    if (d > 0.0)
    {
      distances[level] = d;
    }
  }
  if (distances == this->CullDistances)
  {
    return; // a forest copies them every frame: nothing to rebuild
  }
  this->CullDistances = distances;
  this->CullTime.Modified();
  this->Modified();
}

void vtkTreeLeafMapper::SetFlutterAttributes(bool on, unsigned int seed)
{
  if (on != this->FlutterAttributes || seed != this->FlutterSeed)
  {
    this->FlutterAttributes = on;
    this->FlutterSeed = seed;
    this->CullTime.Modified(); // the level-of-detail arrays are rebuilt
    this->Modified();
  }
}

//------------------------------------------------------------------------------
vtkMTimeType vtkTreeLeafMapper::LODKey(vtkPolyData* input) const
{
  vtkCellData* cells = input->GetCellData();
  vtkDataArray* leafIds = cells->GetArray(treeremodel::arrays::LeafId);
  vtkDataArray* attach = cells->GetArray(treeremodel::arrays::LeafAttachPoint);
  vtkDataArray* bones = cells->GetArray(treeremodel::arrays::LeafBone);
  vtkDataArray* levels = input->GetFieldData()->GetArray(treeremodel::arrays::BoneLevel);
  // The cells, their leaf arrays and the culls only (a flutter moves the points every frame,
  // not these).
  const vtkMTimeType key = std::max({ input->GetPolys()->GetMTime(),
    this->CullTime.GetMTime(),
    leafIds ? leafIds->GetMTime() : 0,
    attach ? attach->GetMTime() : 0,
    bones ? bones->GetMTime() : 0,
    levels ? levels->GetMTime() : 0 });
  return key * 31 + static_cast<vtkMTimeType>(input->GetNumberOfPoints());
}

vtkPolyData* vtkTreeLeafMapper::UpdateLODInput(vtkPolyData* input)
{
  vtkCellData* cells = input->GetCellData();
  vtkDataArray* leafIds = cells->GetArray(treeremodel::arrays::LeafId);
  vtkDataArray* attach = cells->GetArray(treeremodel::arrays::LeafAttachPoint);
  vtkDataArray* bones = cells->GetArray(treeremodel::arrays::LeafBone);
  vtkDataArray* levels = input->GetFieldData()->GetArray(treeremodel::arrays::BoneLevel);
  vtkCellArray* polys = input->GetPolys();
  const vtkIdType numPoints = input->GetNumberOfPoints();
  const vtkMTimeType key = this->LODKey(input);
  if (!this->LODPointArray || key != this->LODArraysKey ||
    this->LODPointArray->GetNumberOfTuples() != numPoints)
  {
    this->LODArraysKey = key;
    this->LODPointArray = vtkSmartPointer<vtkFloatArray>::New();
    this->LODPointArray->SetName("LeafLOD");
    this->LODPointArray->SetNumberOfComponents(4);
    this->LODPointArray->SetNumberOfTuples(numPoints);
    this->CullPointArray = vtkSmartPointer<vtkFloatArray>::New();
    this->CullPointArray->SetName("LeafCullDistance");
    this->CullPointArray->SetNumberOfTuples(numPoints);
    this->FlutterPointArray = nullptr;
    vtkDataArray* across = cells->GetArray(treeremodel::arrays::LeafAcross);
    if (this->FlutterAttributes)
    {
      this->FlutterPointArray = vtkSmartPointer<vtkFloatArray>::New();
      this->FlutterPointArray->SetName("LeafFlutter");
      this->FlutterPointArray->SetNumberOfComponents(4);
      this->FlutterPointArray->SetNumberOfTuples(numPoints);
      this->FlutterPointArray->Fill(0.0f);
    }
    // Without attach points a point is its own pivot (no scaling), rank 0, never culled.
    for (vtkIdType p = 0; p < numPoints; ++p)
    {
      double x[3];
      input->GetPoint(p, x);
      this->LODPointArray->SetTuple4(p, x[0], x[1], x[2], 0.0);
      this->CullPointArray->SetValue(p, 0.0f);
    }
    this->LeafAttach.clear();
    this->LeafRanks.clear();
    this->LeafCulls.clear();
    this->LeafTriangles.clear();
    const vtkIdType numCells = polys->GetNumberOfCells();
    const bool usable = attach && attach->GetNumberOfComponents() == 3 &&
      attach->GetNumberOfTuples() >= numCells && input->GetNumberOfCells() == numCells;
    std::unordered_map<long long, std::size_t> leafIndex; // leaf id -> its CPU record
    vtkIdType n = 0;
    const vtkIdType* pts = nullptr;
    for (vtkIdType c = 0; usable && c < numCells; ++c)
    {
      // ids and levels of an unchecked input: converted only where they are in range
      const vtkIdType given = leafIds && leafIds->GetNumberOfTuples() > c
        ? treeremodel::IndexFromValue(leafIds->GetComponent(c, 0), VTK_ID_MAX)
        : -1;
      const long long id = static_cast<long long>(given >= 0 ? given : c);
      double a[3];
      attach->GetTuple(c, a);
      double cull = 0.0;
      if (bones && levels && bones->GetNumberOfTuples() > c)
      {
        const vtkIdType bone =
          treeremodel::IndexFromValue(bones->GetComponent(c, 0), levels->GetNumberOfTuples());
        int level = -1;
        if (bone >= 0 && treeremodel::IntFromValue(levels->GetComponent(bone, 0), level))
        {
          cull = this->GetLevelCullDistance(level);
        }
      }
      const double rank = treeremodel::LeafRank(id);
      const auto record = leafIndex.emplace(id, this->LeafRanks.size());
      if (record.second)
      {
        this->LeafAttach.insert(this->LeafAttach.end(), a, a + 3);
        this->LeafRanks.push_back(rank);
        this->LeafCulls.push_back(cull);
        this->LeafTriangles.push_back(0);
      }
      double flutter[4] = { 0.0, 0.0, 0.0, 0.0 };
      if (this->FlutterPointArray && across && across->GetNumberOfComponents() == 3 &&
        across->GetNumberOfTuples() > c)
      {
        FlutterOf(across, c, static_cast<int>(id), this->FlutterSeed, flutter);
      }
      polys->GetCellAtId(c, n, pts);
      this->LeafTriangles[record.first->second] += std::max<vtkIdType>(0, n - 2);
      for (vtkIdType k = 0; k < n; ++k)
      {
        if (pts[k] >= 0 && pts[k] < numPoints)
        {
          this->LODPointArray->SetTuple4(pts[k], a[0], a[1], a[2], rank);
          this->CullPointArray->SetValue(pts[k], static_cast<float>(cull));
          if (this->FlutterPointArray)
          {
            this->FlutterPointArray->SetTuple(pts[k], flutter);
          }
        }
      }
    }
  }
  if (!this->LODInput || this->LODSource != input || this->LODInputMTime != input->GetMTime() ||
    this->LODInput->GetPointData()->GetArray("LeafLOD") != this->LODPointArray)
  {
    this->LODSource = input;
    this->LODInputMTime = input->GetMTime();
    if (!this->LODInput)
    {
      this->LODInput = vtkSmartPointer<vtkPolyData>::New();
    }
    this->LODInput->ShallowCopy(input);
    this->LODInput->GetPointData()->AddArray(this->LODPointArray);
    this->LODInput->GetPointData()->AddArray(this->CullPointArray);
    if (this->FlutterPointArray)
    {
      this->LODInput->GetPointData()->AddArray(this->FlutterPointArray);
    }
  }
  return this->LODInput;
}

void vtkTreeLeafMapper::EyeInModel(vtkRenderer* ren, vtkActor* act, double eye[3]) const
{
  double world[4] = { 0.0, 0.0, 0.0, 1.0 };
  ren->GetActiveCamera()->GetPosition(world);
  vtkNew<vtkMatrix4x4> toModel;
  vtkMatrix4x4::Invert(act->GetMatrix(), toModel);
  double model[4];
  toModel->MultiplyPoint(world, model);
  for (int i = 0; i < 3; ++i)
  {
    eye[i] = model[i] / (model[3] != 0.0 ? model[3] : 1.0);
  }
}

void vtkTreeLeafMapper::CountDrawnLeaves(vtkRenderer* ren, vtkActor* act)
{
  double eye[3];
  this->EyeInModel(ren, act, eye);
  this->ResetLeafCounts();
  this->AccumulateLeafCounts(eye, treeremodel::LargestStretch(act->GetMatrix()->GetData()));
}

void vtkTreeLeafMapper::ResetLeafCounts()
{
  this->LastDrawnLeafCount = 0;
  this->LastUnculledLeafCount = 0;
  this->LastDrawnCardArea = 0.0;
  this->LastDrawnLeafTriangles = 0;
}

vtkIdType vtkTreeLeafMapper::AccumulateLeafCounts(const double eye[3], double toWorld)
{
  const vtkIdType before = this->LastDrawnLeafCount;
  treeremodel::LeafThinningOptions thinning;
  thinning.StartDistance = this->ThinningStartDistance;
  thinning.Exponent = this->ThinningExponent;
  thinning.MinimumFraction = this->ThinningMinimumFraction;
  thinning.FadeWidth = this->ThinningFadeWidth;
  for (std::size_t leaf = 0; leaf < this->LeafRanks.size(); ++leaf)
  {
    const double* a = &this->LeafAttach[3 * leaf];
    const double d = toWorld *
      std::sqrt((a[0] - eye[0]) * (a[0] - eye[0]) + (a[1] - eye[1]) * (a[1] - eye[1]) +
        (a[2] - eye[2]) * (a[2] - eye[2]));
    if (this->LeafCulls[leaf] > 0.0 && d > this->LeafCulls[leaf])
    {
      continue;
    }
    ++this->LastUnculledLeafCount;
    const double scale = treeremodel::LeafCardScale(this->LeafRanks[leaf], d, thinning);
    if (scale > 0.0)
    {
      ++this->LastDrawnLeafCount;
      this->LastDrawnLeafTriangles += this->LeafTriangles[leaf];
      this->LastDrawnCardArea += scale * scale;
    }
  }
  return this->LastDrawnLeafCount - before;
}

vtkIdType vtkTreeLeafMapper::CountLeavesToDraw(vtkRenderer* ren, vtkActor* act)
{
  vtkPolyData* input = this->GetInput();
  if (!ren || !act || !ren->GetActiveCamera() || !input || !this->LODPointArray ||
    !input->GetPolys() || this->LODKey(input) != this->LODArraysKey)
  {
    return -1;
  }
  // The counts are those of the last draw again afterwards.
  const vtkIdType drawn = this->LastDrawnLeafCount, unculled = this->LastUnculledLeafCount,
                  triangles = this->LastDrawnLeafTriangles;
  const double area = this->LastDrawnCardArea;
  this->CountDrawnLeaves(ren, act);
  const vtkIdType now = this->LastDrawnLeafCount;
  this->LastDrawnLeafCount = drawn;
  this->LastUnculledLeafCount = unculled;
  this->LastDrawnLeafTriangles = triangles;
  this->LastDrawnCardArea = area;
  return now;
}

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::RenderPieceStart(vtkRenderer* ren, vtkActor* act)
{
  // The buffers are built from the input with the level-of-detail attributes.
  this->CurrentInput = this->UpdateLODInput(this->CurrentInput);
  this->CountDrawnLeaves(ren, act);
  this->Superclass::RenderPieceStart(ren, act);
  this->UpdatePoses(ren);
  this->Poses->GetTexture()->Activate();
  this->LastDrawPosed = this->Posed;
}

void vtkTreeLeafMapper::RenderPieceFinish(vtkRenderer* ren, vtkActor* act)
{
  if (vtkTextureObject* poses = this->Poses->GetTexture())
  {
    poses->Deactivate();
  }
  this->Superclass::RenderPieceFinish(ren, act);
}

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::ReplaceShaderValues(std::map<vtkShader::Type, vtkShader*> shaders,
  vtkRenderer* ren,
  vtkActor* act)
{
  this->Superclass::ReplaceShaderValues(shaders, ren, act);
  vtkShader* vertex = shaders[vtkShader::Vertex];
  std::string source = vertex->GetSource();
  const auto main = source.find("void main()");
  const auto body = main == std::string::npos ? main : source.find('{', main);
  if (body == std::string::npos)
  {
    return; // not the polydata template: drawn unskinned
  }
  // The position (and normal) lines the superclass wrote read the skinned values instead.
  ReplaceAll(source, "* vertexMC;", "* leafSkinnedMC;");
  const bool normals =
    ReplaceAll(source, "normalMatrix * normalMC", "normalMatrix * leafSkinnedNormal") > 0;
  source.insert(body + 1, SkinCode(normals));
  source.insert(main, this->GetShaderDefines() + SkinDeclarations);
  vertex->SetSource(source);
}

void vtkTreeLeafMapper::SetMapperShaderParameters(vtkOpenGLHelper& cellBO,
  vtkRenderer* ren,
  vtkActor* act)
{
  this->Superclass::SetMapperShaderParameters(cellBO, ren, act);
  vtkShaderProgram* program = cellBO.Program;
  if (program && this->Poses->GetTexture() && program->IsUniformUsed("leafPoses"))
  {
    program->SetUniformi("leafPoses", this->Poses->GetTexture()->GetTextureUnit());
    program->SetUniformi("leafPosed", this->Posed ? 1 : 0);
    program->SetUniformf("leafPoseScale", 1.0f);
  }
  if (program && program->IsUniformUsed("leafEyeMC"))
  {
    double eye[3];
    this->EyeInModel(ren, act, eye);
    const float eyeF[3] = {
      static_cast<float>(eye[0]), static_cast<float>(eye[1]), static_cast<float>(eye[2])
    };
    program->SetUniform3f("leafEyeMC", eyeF);
    program->SetUniformf(
      "leafToWorld", static_cast<float>(treeremodel::LargestStretch(act->GetMatrix()->GetData())));
  }
  // (a subclass's instanced path reads its eye from its instance records)
  if (program && program->IsUniformUsed("leafThinning"))
  {
    program->SetUniformi("leafThinning", this->ThinningStartDistance > 0.0 ? 1 : 0);
    program->SetUniformf("leafThinStart", static_cast<float>(this->ThinningStartDistance));
    program->SetUniformf("leafThinExponent", static_cast<float>(this->ThinningExponent));
    program->SetUniformf("leafThinMinimum", static_cast<float>(this->ThinningMinimumFraction));
    program->SetUniformf("leafThinFade", static_cast<float>(this->ThinningFadeWidth));
  }
}

//------------------------------------------------------------------------------
vtkTexture* vtkTreeLeafMapper::NewBuiltInLeafTexture()
{
  const int w = 64, h = 128;
  vtkNew<vtkImageData> image;
  image->SetDimensions(w, h, 1);
  vtkNew<vtkUnsignedCharArray> rgba;
  rgba->SetNumberOfComponents(4);
  rgba->SetNumberOfTuples(w * h);
  for (int j = 0; j < h; ++j)
  {
    const double v = (j + 0.5) / h;
    const double blade = v < 0.08 ? 0.0 : (v - 0.08) / 0.92;
    const double half =
      v < 0.08 ? 0.035 : 0.48 * std::pow(std::sin(3.14159265358979 * blade), 0.75);
    for (int i = 0; i < w; ++i)
    {
      const double u = (i + 0.5) / w - 0.5;
      const bool inside = std::fabs(u) < half;
      const double rib = std::exp(-std::pow(u / 0.03, 2.0)) * (v < 0.95 ? 1.0 : 0.0);
      const double shade = 0.85 + 0.15 * std::cos(12.0 * blade) * (std::fabs(u) / (half + 1e-9));
      unsigned char* px = rgba->GetPointer(4 * (j * w + i));
      px[0] = static_cast<unsigned char>(std::min(255.0, (70 + 60 * rib) * shade));
      px[1] = static_cast<unsigned char>(std::min(255.0, (135 + 50 * rib) * shade));
      px[2] = static_cast<unsigned char>(std::min(255.0, (45 + 30 * rib) * shade));
      px[3] = inside ? 255 : 0;
    }
  }
  image->GetPointData()->SetScalars(rgba);
  vtkTexture* texture = vtkTexture::New();
  texture->SetInputData(image);
  texture->InterpolateOn();
  texture->RepeatOff();
  texture->EdgeClampOn();
  return texture;
}

void vtkTreeLeafMapper::SetUpLeafActor(vtkActor* actor, vtkTexture* texture)
{
  vtkSmartPointer<vtkTexture> leaf = texture;
  if (!leaf)
  {
    leaf = vtk::TakeSmartPointer(NewBuiltInLeafTexture());
  }
  actor->SetTexture(leaf);
  actor->ForceOpaqueOn(); // alpha-tested below: the opaque pass, with depth
  vtkProperty* p = actor->GetProperty();
  p->SetColor(1.0, 1.0, 1.0); // the texture's colour
  p->SetAmbient(0.25);
  p->SetDiffuse(0.8);
  p->SetSpecular(0.05);
  p->BackfaceCullingOff();
  actor->GetShaderProperty()->ClearAllFragmentShaderReplacements();
  actor->GetShaderProperty()->AddFragmentShaderReplacement("//VTK::TCoord::Impl",
    true,
    "//VTK::TCoord::Impl\n  if (gl_FragData[0].a < 0.5) { discard; }\n",
    false);
}

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::ReleaseGraphicsResources(vtkWindow* window)
{
  this->Poses->ReleaseGraphicsResources(window);
  this->PoseArray = nullptr;
  this->LODSource = nullptr;
  this->LODInput = nullptr;
  this->Superclass::ReleaseGraphicsResources(window);
}

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LastDrawPosed: " << this->LastDrawPosed << "\n";
  os << indent << "ThinningStartDistance: " << this->ThinningStartDistance << "\n";
  os << indent << "ThinningExponent: " << this->ThinningExponent << "\n";
  os << indent << "ThinningMinimumFraction: " << this->ThinningMinimumFraction << "\n";
  os << indent << "ThinningFadeWidth: " << this->ThinningFadeWidth << "\n";
  os << indent << "LevelCullDistances: " << this->CullDistances.size() << "\n";
  os << indent << "LastDrawnLeafCount: " << this->LastDrawnLeafCount << "\n";
}
