// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeGLTFWriter.h"

#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkErrorCode.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkWindAnimator.h"

#include "BoneAnimation.h"
#include "SkeletonArrays.h"
#include "SkinExport.h"
#include "TreeDataValidation.h"
#include "TreeRefinementMath.h" // refine::FixSeam, the mapper's u unwrapping

// The container: tinygltf (Debian's libtinygltf-dev) with nlohmann-json; no images. Its
// implementation is compiled here with hidden visibility, so this library exports none of
// it and cannot clash with another copy in the same process (a ParaView plugin's). The
// headers it includes come first, outside the hidden region.
#include <algorithm>
#include <cassert>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#pragma GCC visibility push(hidden)
#include <tiny_gltf.h>
#pragma GCC visibility pop

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkTreeGLTFWriter);

namespace
{
/// One primitive of the tree's mesh, skinned on the tree's skin. The bark is one; the
/// leaves (a later issue) will be another with their own material.
struct SkinnedPrimitive
{
  std::vector<float> Positions, Normals, TexCoords; // 3, 3, 2 per vertex
  std::vector<std::uint16_t> Joints;                // 4 per vertex
  std::vector<float> Weights;                       // 4 per vertex
  std::vector<std::uint32_t> Indices;               // 3 per triangle
  int Material = 0;
  std::size_t VertexCount() const { return this->Positions.size() / 3; }
};

/// The buffer under construction: views appended 4-byte aligned.
class BufferBuilder
{
public:
  explicit BufferBuilder(tinygltf::Model& model)
    : Model(model)
  {
  }

  int AddView(const void* data, std::size_t bytes, int target)
  {
    while (this->Data.size() % 4 != 0)
    {
      this->Data.push_back(0);
    }
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = this->Data.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    this->Data.insert(this->Data.end(), p, p + bytes);
    this->Model.bufferViews.push_back(view);
    return static_cast<int>(this->Model.bufferViews.size() - 1);
  }

  int AddAccessor(int view,
    std::size_t byteOffset,
    int componentType,
    std::size_t count,
    int type,
    std::vector<double> minValues = {},
    std::vector<double> maxValues = {})
  {
    tinygltf::Accessor a;
    a.bufferView = view;
    a.byteOffset = byteOffset;
    a.componentType = componentType;
    a.count = count;
    a.type = type;
    a.minValues = std::move(minValues);
    a.maxValues = std::move(maxValues);
    this->Model.accessors.push_back(a);
    return static_cast<int>(this->Model.accessors.size() - 1);
  }

  template<typename T>
  int AddArray(const std::vector<T>& values,
    int componentType,
    int type,
    int components,
    int target,
    bool bounds = false)
  {
    const int view = this->AddView(values.data(), values.size() * sizeof(T), target);
    std::vector<double> lo, hi;
    if (bounds)
    {
      lo.assign(static_cast<std::size_t>(components), 0.0);
      hi.assign(static_cast<std::size_t>(components), 0.0);
      for (std::size_t i = 0; i < values.size(); ++i)
      {
        const auto c = i % static_cast<std::size_t>(components);
        const double v = static_cast<double>(values[i]);
        lo[c] = i < static_cast<std::size_t>(components) ? v : std::min(lo[c], v);
        hi[c] = i < static_cast<std::size_t>(components) ? v : std::max(hi[c], v);
      }
    }
    return this->AddAccessor(view,
      0,
      componentType,
      values.size() / static_cast<std::size_t>(components),
      type,
      std::move(lo),
      std::move(hi));
  }

  void Finish()
  {
    tinygltf::Buffer buffer;
    buffer.data = std::move(this->Data);
    this->Model.buffers.push_back(std::move(buffer));
  }

private:
  tinygltf::Model& Model;
  std::vector<unsigned char> Data;
};

bool EndsWith(const std::string& s, const std::string& tail)
{
  if (s.size() < tail.size())
  {
    return false;
  }
  for (std::size_t i = 0; i < tail.size(); ++i)
  {
    if (std::tolower(static_cast<unsigned char>(s[s.size() - tail.size() + i])) != tail[i])
    {
      return false;
    }
  }
  return true;
}

/// Linear blend skinning of `p` by four joints' skin matrices.
glm::vec3 SkinByJoints(glm::vec3 p,
  const std::uint16_t* joints,
  const float* weights,
  const std::vector<treeremodel::BonePose>& skin)
{
  int ids[4];
  for (int k = 0; k < 4; ++k)
  {
    ids[k] = joints[k];
  }
  return treeremodel::SkinPoint(p, ids, weights, 4, skin);
}
} // namespace

vtkTreeGLTFWriter::vtkTreeGLTFWriter()
  : WindAnimator(vtkSmartPointer<vtkWindAnimator>::New())
{
}

vtkTreeGLTFWriter::~vtkTreeGLTFWriter()
{
  this->SetFileName(nullptr);
}

vtkWindAnimator* vtkTreeGLTFWriter::GetWindAnimator()
{
  return this->WindAnimator;
}

void vtkTreeGLTFWriter::SetWindAnimator(vtkWindAnimator* animator)
{
  if (animator && animator != this->WindAnimator)
  {
    this->WindAnimator = animator;
    this->Modified();
  }
}

int vtkTreeGLTFWriter::FillInputPortInformation(int, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  return 1;
}

void vtkTreeGLTFWriter::WriteData()
{
  this->NumberOfJoints = this->NumberOfMergedBranches = this->NumberOfKeyframes = 0;
  this->NumberOfVertices = this->NumberOfTriangles = 0;
  this->MergeDisplacementRest = this->MergeDisplacementClip = 0.0;
  this->SourcePointIds.clear();
  const std::string file = this->FileName ? this->FileName : "";
  auto fail = [&](const std::string& message, unsigned long code)
  {
    vtkErrorMacro(<< message);
    this->SetErrorCode(code);
  };
  if (file.empty())
  {
    fail("No FileName to write the glTF file to.", vtkErrorCode::NoFileNameError);
    return;
  }
  vtkPolyData* input = vtkPolyData::SafeDownCast(this->GetInput());
  vtkPointData* pd = input ? input->GetPointData() : nullptr;
  vtkFieldData* fd = input ? input->GetFieldData() : nullptr;
  if (!input || input->GetNumberOfPolys() == 0)
  {
    fail("The input has no triangles: nothing to write.", vtkErrorCode::UserError);
    return;
  }
  if (!pd->GetArray("BoneIds") || !pd->GetArray("BoneWeights") || !fd->GetArray("BoneStart"))
  {
    fail("The input is not a remodelled tree (no point BoneIds/BoneWeights or field "
         "BoneStart: no skin to write); remodel it first (vtkTreeRemodeler, "
         "tree-remodel remodel --mesh). Nothing written.",
      vtkErrorCode::UserError);
    return;
  }
  std::string error;
  if (!treeremodel::ValidateRemodelledTree(input,
        treeremodel::TreePoints | treeremodel::TreeTriangles | treeremodel::TreeAttributeSizes |
          treeremodel::TreePointBones | treeremodel::TreeTextureCoordinates |
          treeremodel::TreeNormals | treeremodel::TreeBoneHierarchy,
        error))
  {
    fail("Invalid input: " + error + ". Nothing written.", vtkErrorCode::UserError);
    return;
  }
  treeremodel::BoneTable bones;
  if (!treeremodel::BoneTableFromFieldData(fd, bones, error))
  {
    fail("Invalid input: " + error + ". Nothing written.", vtkErrorCode::UserError);
    return;
  }
  const auto numBones = static_cast<int>(bones.size());
  if (numBones == 0)
  {
    fail("The input has no bones. Nothing written.", vtkErrorCode::UserError);
    return;
  }
  // JOINTS_0 is at most 16-bit: a bigger skeleton must be merged.
  const int cap = this->MaxJoints > 0 ? this->MaxJoints : 65536;
  if (this->MaxJoints == 0 && numBones > cap)
  {
    fail("The tree has " + std::to_string(numBones) +
        " bones; glTF's JOINTS_0 holds at most 65536 joints: set MaxJoints (--max-joints) to " +
        "merge the smallest branches. Nothing written.",
      vtkErrorCode::UserError);
    return;
  }
  const treeremodel::JointMerge merge = treeremodel::MergeJoints(bones, cap);
  if (!merge.Error.empty())
  {
    fail("Cannot fit the skin: " + merge.Error + ". Nothing written.", vtkErrorCode::UserError);
    return;
  }
  const std::size_t numJoints = merge.JointBone.size();
  this->NumberOfJoints = static_cast<int>(numJoints);
  this->NumberOfMergedBranches = merge.MergedBranches;
  this->UpdateProgress(0.1);

  // --- The bark primitive -------------------------------------------------------------
  const vtkIdType numPoints = input->GetNumberOfPoints();
  vtkDataArray* ids = pd->GetArray("BoneIds");
  vtkDataArray* weights = pd->GetArray("BoneWeights");
  vtkDataArray* tcoords = pd->GetTCoords() ? pd->GetTCoords() : pd->GetArray("TextureCoordinates");
  vtkDataArray* pointBranch = pd->GetArray("BranchId");
  vtkDataArray* normals = pd->GetNormals();
  std::vector<int> boneIds(static_cast<std::size_t>(4 * numPoints));
  std::vector<float> boneWeights(static_cast<std::size_t>(4 * numPoints));
  std::vector<glm::vec3> rest(static_cast<std::size_t>(numPoints));
  for (vtkIdType i = 0; i < numPoints; ++i)
  {
    double p[3];
    input->GetPoint(i, p);
    rest[static_cast<std::size_t>(i)] = glm::vec3(p[0], p[1], p[2]);
    for (int k = 0; k < 4; ++k)
    {
      boneIds[static_cast<std::size_t>(4 * i + k)] = static_cast<int>(ids->GetComponent(i, k));
      boneWeights[static_cast<std::size_t>(4 * i + k)] =
        static_cast<float>(weights->GetComponent(i, k));
    }
  }
  // v in world units: the wrapper writes arc length / the branch's root width.
  std::map<int, double> branchRootWidth;
  for (int k = 0; k < numBones; ++k)
  {
    branchRootWidth.emplace(bones.Branch[static_cast<std::size_t>(k)],
      bones.BranchRootWidth[static_cast<std::size_t>(k)]);
  }
  auto vScale = [&](vtkIdType i)
  {
    int branch = -1;
    if (pointBranch && pointBranch->GetNumberOfComponents() == 1)
    {
      branch = static_cast<int>(pointBranch->GetComponent(i, 0));
    }
    else
    {
      const int b = boneIds[static_cast<std::size_t>(4 * i)];
      branch = b >= 0 ? bones.Branch[static_cast<std::size_t>(b)] : -1;
    }
    const auto it = branchRootWidth.find(branch);
    return it == branchRootWidth.end() ? 1.0 : it->second;
  };
  // Area-weighted vertex normals where the input has none.
  std::vector<glm::dvec3> vertexNormal(static_cast<std::size_t>(numPoints), glm::dvec3(0.0));
  vtkCellArray* polys = input->GetPolys();
  const vtkIdType numTriangles = polys->GetNumberOfCells();
  std::vector<std::array<vtkIdType, 3>> triangles(static_cast<std::size_t>(numTriangles));
  {
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    vtkIdType t = 0;
    for (polys->InitTraversal(); polys->GetNextCell(npts, pts); ++t)
    {
      triangles[static_cast<std::size_t>(t)] = { pts[0], pts[1], pts[2] };
      const glm::dvec3 a(rest[static_cast<std::size_t>(pts[0])]);
      const glm::dvec3 b(rest[static_cast<std::size_t>(pts[1])]);
      const glm::dvec3 c(rest[static_cast<std::size_t>(pts[2])]);
      const glm::dvec3 n = glm::cross(b - a, c - a);
      for (int k = 0; k < 3; ++k)
      {
        vertexNormal[static_cast<std::size_t>(pts[k])] += n;
      }
    }
  }
  if (normals)
  {
    for (vtkIdType i = 0; i < numPoints; ++i)
    {
      double n[3];
      normals->GetTuple(i, n);
      vertexNormal[static_cast<std::size_t>(i)] = glm::dvec3(n[0], n[1], n[2]);
    }
  }

  SkinnedPrimitive bark;
  // Vertices: one per (input point, u shifted by a turn or not), made on first use.
  std::vector<std::array<std::int64_t, 2>> vertexOf(
    static_cast<std::size_t>(numPoints), { { -1, -1 } });
  auto addVertex = [&](vtkIdType i, glm::vec2 uv, int shifted)
  {
    std::int64_t& v = vertexOf[static_cast<std::size_t>(i)][static_cast<std::size_t>(shifted)];
    if (v >= 0)
    {
      return static_cast<std::uint32_t>(v);
    }
    v = static_cast<std::int64_t>(this->SourcePointIds.size());
    this->SourcePointIds.push_back(i);
    const glm::vec3 p = rest[static_cast<std::size_t>(i)];
    bark.Positions.insert(bark.Positions.end(), { p.x, p.y, p.z });
    glm::dvec3 n = vertexNormal[static_cast<std::size_t>(i)];
    const double len = glm::length(n);
    n = len > 0.0 && std::isfinite(len) ? n / len : glm::dvec3(0.0, 0.0, 1.0);
    bark.Normals.insert(bark.Normals.end(),
      { static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z) });
    bark.TexCoords.insert(
      bark.TexCoords.end(), { uv.x, static_cast<float>(static_cast<double>(uv.y) * vScale(i)) });
    std::array<std::uint16_t, 4> j;
    std::array<float, 4> w;
    const auto o = static_cast<std::size_t>(4 * i);
    treeremodel::JointWeights(&boneIds[o], &boneWeights[o], 4, merge.BoneJoint, j, w);
    bark.Joints.insert(bark.Joints.end(), j.begin(), j.end());
    bark.Weights.insert(bark.Weights.end(), w.begin(), w.end());
    return static_cast<std::uint32_t>(v);
  };
  bark.Indices.reserve(static_cast<std::size_t>(3 * numTriangles));
  for (const auto& tri : triangles)
  {
    glm::vec2 uv[3];
    glm::vec2 original[3];
    for (int k = 0; k < 3; ++k)
    {
      uv[k] = glm::vec2(0.0f);
      if (tcoords) // 2 components or more (validated): u and v
      {
        uv[k] = glm::vec2(tcoords->GetComponent(tri[static_cast<std::size_t>(k)], 0),
          tcoords->GetComponent(tri[static_cast<std::size_t>(k)], 1));
      }
      original[k] = uv[k];
    }
    treeremodel::refine::FixSeam(uv);
    for (int k = 0; k < 3; ++k)
    {
      bark.Indices.push_back(
        addVertex(tri[static_cast<std::size_t>(k)], uv[k], uv[k].x != original[k].x ? 1 : 0));
    }
  }
  this->NumberOfVertices = static_cast<vtkIdType>(bark.VertexCount());
  this->NumberOfTriangles = numTriangles;
  this->UpdateProgress(0.3);

  // --- Joints and the clip ------------------------------------------------------------
  const std::vector<treeremodel::JointTransform> restLocal =
    treeremodel::JointLocalTransforms(bones, merge, {});
  double lo[3], hi[3];
  {
    double b[6];
    input->GetBounds(b);
    for (int k = 0; k < 3; ++k)
    {
      lo[k] = b[2 * k];
      hi[k] = b[2 * k + 1];
    }
  }
  const double diagonal = std::sqrt((hi[0] - lo[0]) * (hi[0] - lo[0]) +
    (hi[1] - lo[1]) * (hi[1] - lo[1]) + (hi[2] - lo[2]) * (hi[2] - lo[2]));
  std::vector<float> times;
  std::vector<std::vector<treeremodel::JointTransform>> frames;
  if (this->AnimationDuration > 0.0)
  {
    const double duration = this->AnimationDuration;
    const int steps = std::max(1, static_cast<int>(std::lround(duration * this->FramesPerSecond)));
    // Each keyframe holds every joint's transform: refuse a clip that would not fit in memory.
    if (static_cast<double>(steps + 1) * static_cast<double>(numJoints) > 1e8)
    {
      fail("A clip of " + std::to_string(steps + 1) + " keyframes x " + std::to_string(numJoints) +
          " joints is too large (at most 1e8): shorten it, lower the keyframe rate or the "
          "joints. Nothing written.",
        vtkErrorCode::UserError);
      return;
    }
    const treeremodel::JointMerge all = treeremodel::MergeJoints(bones, 0);
    vtkNew<vtkPolyData> copy;
    copy->ShallowCopy(input);
    this->WindAnimator->SetInputData(copy);
    auto posesAt = [&](double time, std::vector<treeremodel::BonePose>& poses)
    {
      this->WindAnimator->UpdateTimeStep(time);
      vtkPolyData* posed = this->WindAnimator->GetOutput();
      vtkDataArray* array =
        posed ? posed->GetFieldData()->GetArray(treeremodel::BonePoseArrayName) : nullptr;
      return array &&
        treeremodel::BonePosesFromArray(array, static_cast<std::size_t>(numBones), poses, error);
    };
    std::vector<float> skinnedOriginal;
    for (int f = 0; f <= steps; ++f)
    {
      const double t = duration * f / steps;
      std::vector<treeremodel::BonePose> poses;
      if (!posesAt(this->LoopAnimation ? t + duration : t, poses))
      {
        this->WindAnimator->SetInputData(nullptr);
        fail("The wind animator could not pose the tree" +
            (error.empty() ? std::string() : ": " + error) + ". Nothing written.",
          vtkErrorCode::UserError);
        return;
      }
      if (this->LoopAnimation)
      {
        // Cross-fade from the pose at t + D to the pose at t: equal ends, no jump.
        std::vector<treeremodel::BonePose> now;
        posesAt(t, now);
        std::vector<treeremodel::JointTransform> a =
          treeremodel::JointLocalTransforms(bones, all, poses);
        const std::vector<treeremodel::JointTransform> b =
          treeremodel::JointLocalTransforms(bones, all, now);
        const double s = static_cast<double>(f) / steps;
        for (std::size_t k = 0; k < a.size(); ++k)
        {
          a[k].Translation = glm::mix(a[k].Translation, b[k].Translation, s);
          a[k].Rotation = glm::slerp(a[k].Rotation, b[k].Rotation, s);
        }
        poses = treeremodel::JointSkinMatrices(bones, all, a);
      }
      frames.push_back(treeremodel::JointLocalTransforms(bones, merge, poses));
      times.push_back(static_cast<float>(t));
      if (merge.MergedBranches > 0)
      {
        // What the merge costs at this keyframe: the file's skinning against every bone's.
        const std::vector<treeremodel::BonePose> skin =
          treeremodel::JointSkinMatrices(bones, merge, frames.back());
        const std::size_t nv = bark.VertexCount();
        std::vector<double> worst(nv, 0.0);
        vtkSMPTools::For(0,
          static_cast<vtkIdType>(nv),
          [&](vtkIdType begin, vtkIdType end)
          {
            for (vtkIdType v = begin; v < end; ++v)
            {
              const auto src = static_cast<std::size_t>(this->SourcePointIds[v]);
              const auto u = static_cast<std::size_t>(v);
              const glm::vec3 p = rest[src];
              const glm::vec3 a =
                treeremodel::SkinPoint(p, &boneIds[4 * src], &boneWeights[4 * src], 4, poses);
              const glm::vec3 b = SkinByJoints(p, &bark.Joints[4 * u], &bark.Weights[4 * u], skin);
              worst[u] = glm::distance(glm::dvec3(a), glm::dvec3(b));
            }
          });
        for (double d : worst)
        {
          this->MergeDisplacementClip = std::max(this->MergeDisplacementClip, d);
        }
      }
      this->UpdateProgress(0.3 + 0.5 * f / steps);
    }
    this->WindAnimator->SetInputData(nullptr);
    this->NumberOfKeyframes = static_cast<int>(times.size());
  }

  // --- The glTF model -----------------------------------------------------------------
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "TreeRemodel vtkTreeGLTFWriter";
  BufferBuilder buffer(model);

  tinygltf::Material material;
  material.name = "Bark";
  material.pbrMetallicRoughness.baseColorFactor = {
    this->BarkColor[0], this->BarkColor[1], this->BarkColor[2], 1.0
  };
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.9;
  model.materials.push_back(material);

  tinygltf::Mesh mesh;
  mesh.name = "Tree";
  for (const SkinnedPrimitive* prim : { &bark })
  {
    tinygltf::Primitive p;
    p.mode = TINYGLTF_MODE_TRIANGLES;
    p.material = prim->Material;
    p.attributes["POSITION"] = buffer.AddArray(prim->Positions,
      TINYGLTF_COMPONENT_TYPE_FLOAT,
      TINYGLTF_TYPE_VEC3,
      3,
      TINYGLTF_TARGET_ARRAY_BUFFER,
      true);
    p.attributes["NORMAL"] = buffer.AddArray(prim->Normals,
      TINYGLTF_COMPONENT_TYPE_FLOAT,
      TINYGLTF_TYPE_VEC3,
      3,
      TINYGLTF_TARGET_ARRAY_BUFFER);
    p.attributes["TEXCOORD_0"] = buffer.AddArray(prim->TexCoords,
      TINYGLTF_COMPONENT_TYPE_FLOAT,
      TINYGLTF_TYPE_VEC2,
      2,
      TINYGLTF_TARGET_ARRAY_BUFFER);
    if (numJoints <= 256)
    {
      std::vector<std::uint8_t> small(prim->Joints.begin(), prim->Joints.end());
      p.attributes["JOINTS_0"] = buffer.AddArray(small,
        TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
        TINYGLTF_TYPE_VEC4,
        4,
        TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    else
    {
      p.attributes["JOINTS_0"] = buffer.AddArray(prim->Joints,
        TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
        TINYGLTF_TYPE_VEC4,
        4,
        TINYGLTF_TARGET_ARRAY_BUFFER);
    }
    p.attributes["WEIGHTS_0"] = buffer.AddArray(prim->Weights,
      TINYGLTF_COMPONENT_TYPE_FLOAT,
      TINYGLTF_TYPE_VEC4,
      4,
      TINYGLTF_TARGET_ARRAY_BUFFER);
    if (prim->VertexCount() <= 65535)
    {
      std::vector<std::uint16_t> small(prim->Indices.begin(), prim->Indices.end());
      p.indices = buffer.AddArray(small,
        TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
        TINYGLTF_TYPE_SCALAR,
        1,
        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    else
    {
      p.indices = buffer.AddArray(prim->Indices,
        TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
        TINYGLTF_TYPE_SCALAR,
        1,
        TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
    }
    mesh.primitives.push_back(p);
  }
  model.meshes.push_back(mesh);

  // Nodes: 0 the mesh, 1 the skeleton root, 2 + j joint j.
  tinygltf::Node meshNode;
  meshNode.name = "Tree";
  meshNode.mesh = 0;
  meshNode.skin = 0;
  model.nodes.push_back(meshNode);
  tinygltf::Node rootNode;
  rootNode.name = "TreeSkeleton";
  model.nodes.push_back(rootNode);
  constexpr int firstJointNode = 2;
  for (std::size_t j = 0; j < numJoints; ++j)
  {
    tinygltf::Node node;
    node.name = "bone_" + std::to_string(merge.JointBone[j]);
    const glm::dvec3 t = restLocal[j].Translation;
    node.translation = { t.x, t.y, t.z };
    model.nodes.push_back(node);
  }
  for (std::size_t j = 0; j < numJoints; ++j)
  {
    const int p = merge.JointParent[j];
    const int parentNode = p < 0 ? 1 : firstJointNode + p;
    model.nodes[static_cast<std::size_t>(parentNode)].children.push_back(
      firstJointNode + static_cast<int>(j));
  }
  tinygltf::Skin skin;
  skin.name = "TreeSkin";
  skin.skeleton = 1;
  std::vector<float> inverseBind(16 * numJoints, 0.0f);
  for (std::size_t j = 0; j < numJoints; ++j)
  {
    const glm::vec3 s = bones.Start[static_cast<std::size_t>(merge.JointBone[j])];
    float* m = &inverseBind[16 * j]; // column-major
    m[0] = m[5] = m[10] = m[15] = 1.0f;
    m[12] = -s.x;
    m[13] = -s.y;
    m[14] = -s.z;
    skin.joints.push_back(firstJointNode + static_cast<int>(j));
  }
  skin.inverseBindMatrices =
    buffer.AddArray(inverseBind, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 16, -1);
  model.skins.push_back(skin);

  if (!frames.empty())
  {
    tinygltf::Animation animation;
    animation.name = "Wind";
    const int input =
      buffer.AddArray(times, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 1, -1, true);
    const std::size_t nf = frames.size();
    // Rotations of every joint in one view, one accessor per joint.
    std::vector<float> rotations(4 * nf * numJoints);
    for (std::size_t j = 0; j < numJoints; ++j)
    {
      glm::dquat previous = frames[0][j].Rotation;
      for (std::size_t f = 0; f < nf; ++f)
      {
        glm::dquat q = frames[f][j].Rotation;
        if (glm::dot(q, previous) < 0.0) // the short way round between keyframes
        {
          q = -q;
        }
        previous = q;
        float* r = &rotations[4 * (j * nf + f)];
        r[0] = static_cast<float>(q.x);
        r[1] = static_cast<float>(q.y);
        r[2] = static_cast<float>(q.z);
        r[3] = static_cast<float>(q.w);
      }
    }
    const int rotationView = buffer.AddView(rotations.data(), rotations.size() * sizeof(float), -1);
    // Translations only where a joint's local translation moves (beyond float noise).
    std::vector<std::size_t> moving;
    for (std::size_t j = 0; j < numJoints; ++j)
    {
      for (std::size_t f = 0; f < nf; ++f)
      {
        if (glm::distance(frames[f][j].Translation, restLocal[j].Translation) > 1e-6 * diagonal)
        {
          moving.push_back(j);
          break;
        }
      }
    }
    std::vector<float> translations(3 * nf * moving.size());
    for (std::size_t m = 0; m < moving.size(); ++m)
    {
      for (std::size_t f = 0; f < nf; ++f)
      {
        const glm::dvec3 t = frames[f][moving[m]].Translation;
        float* o = &translations[3 * (m * nf + f)];
        o[0] = static_cast<float>(t.x);
        o[1] = static_cast<float>(t.y);
        o[2] = static_cast<float>(t.z);
      }
    }
    const int translationView = moving.empty()
      ? -1
      : buffer.AddView(translations.data(), translations.size() * sizeof(float), -1);
    auto channel = [&](int output, std::size_t joint, const char* path)
    {
      tinygltf::AnimationSampler sampler;
      sampler.input = input;
      sampler.output = output;
      sampler.interpolation = "LINEAR";
      animation.samplers.push_back(sampler);
      tinygltf::AnimationChannel c;
      c.sampler = static_cast<int>(animation.samplers.size() - 1);
      c.target_node = firstJointNode + static_cast<int>(joint);
      c.target_path = path;
      animation.channels.push_back(c);
    };
    for (std::size_t j = 0; j < numJoints; ++j)
    {
      channel(buffer.AddAccessor(rotationView,
                4 * sizeof(float) * nf * j,
                TINYGLTF_COMPONENT_TYPE_FLOAT,
                nf,
                TINYGLTF_TYPE_VEC4),
        j,
        "rotation");
    }
    for (std::size_t m = 0; m < moving.size(); ++m)
    {
      channel(buffer.AddAccessor(translationView,
                3 * sizeof(float) * nf * m,
                TINYGLTF_COMPONENT_TYPE_FLOAT,
                nf,
                TINYGLTF_TYPE_VEC3),
        moving[m],
        "translation");
    }
    model.animations.push_back(animation);
  }
  buffer.Finish();

  tinygltf::Scene scene;
  scene.name = "Tree";
  scene.nodes = { 0, 1 };
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  this->UpdateProgress(0.9);

  const bool binary = this->Binary == 1 || (this->Binary == -1 && !EndsWith(file, ".gltf"));
  tinygltf::TinyGLTF gltf;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out)
  {
    fail("Cannot write " + file + ": " + std::strerror(errno) + ".",
      vtkErrorCode::CannotOpenFileError);
    return;
  }
  bool written = gltf.WriteGltfSceneToStream(&model, out, false, binary);
  out.close();
  if (!written || !out)
  {
    std::remove(file.c_str()); // no half-written file
    fail("Cannot write " + file + " (disk full?).", vtkErrorCode::OutOfDiskSpaceError);
  }
}

void vtkTreeGLTFWriter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "Binary: " << this->Binary << "\n";
  os << indent << "MaxJoints: " << this->MaxJoints << "\n";
  os << indent << "AnimationDuration: " << this->AnimationDuration << "\n";
  os << indent << "FramesPerSecond: " << this->FramesPerSecond << "\n";
  os << indent << "LoopAnimation: " << this->LoopAnimation << "\n";
  os << indent << "BarkColor: " << this->BarkColor[0] << ", " << this->BarkColor[1] << ", "
     << this->BarkColor[2] << "\n";
}
