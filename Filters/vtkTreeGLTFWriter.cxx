// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeGLTFWriter.h"

#include "vtkAlgorithmOutput.h"
#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkErrorCode.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPNGWriter.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkStringArray.h"
#include "vtkUnsignedCharArray.h"
#include "vtkWindAnimator.h"

#include "BoneAnimation.h"
#include "SkeletonArrays.h"
#include "SkinExport.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"
#include "TreeRefinementMath.h"       // refine::FixSeam, the mapper's u unwrapping
#include "TreeRefinementParameters.h" // DisplacementMapFromImage, as the mapper reads it

// The container: tinygltf (Debian's libtinygltf-dev) with nlohmann-json. Images (the leaf
// texture, the bark normal map) are PNGs from vtkPNGWriter in a buffer view, so tinygltf
// needs no image codec of its own. Its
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
/// One primitive of the tree's mesh, skinned on the tree's skin: the bark, the leaves.
struct SkinnedPrimitive
{
  std::vector<float> Positions, Normals, TexCoords; // 3, 3, 2 per vertex
  std::vector<float> TexCoords1;                    // 2 per vertex, or none
  std::vector<float> Tangents;                      // 4 per vertex (xyz, handedness), or none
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

/// `image` (8-bit, 1 to 4 components, row 0 of the result at the image's top: VTK's
/// last row) as PNG bytes; empty on failure.
std::vector<unsigned char> EncodePNG(vtkImageData* image)
{
  vtkNew<vtkPNGWriter> png;
  png->SetInputData(image);
  png->WriteToMemoryOn();
  png->Write();
  vtkUnsignedCharArray* bytes = png->GetResult();
  if (!bytes || png->GetErrorCode() != 0)
  {
    return {};
  }
  const unsigned char* p = bytes->GetPointer(0);
  return std::vector<unsigned char>(p, p + bytes->GetNumberOfValues());
}

/// `image` with its rows in reverse order: VTK's row 0 is the bottom (t = 0), glTF's
/// first image row is at v = 0, so a texture VTK draws with (s, t) reads the same in glTF.
vtkSmartPointer<vtkImageData> FlippedRows(vtkImageData* image)
{
  int dims[3];
  image->GetDimensions(dims);
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->SetDimensions(dims[0], dims[1], 1);
  const int components = image->GetNumberOfScalarComponents();
  out->AllocateScalars(VTK_UNSIGNED_CHAR, components);
  const auto rowBytes = static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(components);
  const auto* from = static_cast<const unsigned char*>(image->GetScalarPointer());
  auto* to = static_cast<unsigned char*>(out->GetScalarPointer());
  for (int j = 0; j < dims[1]; ++j)
  {
    std::memcpy(to + static_cast<std::size_t>(dims[1] - 1 - j) * rowBytes,
      from + static_cast<std::size_t>(j) * rowBytes,
      rowBytes);
  }
  return out;
}

/// Per-vertex tangents for a normal map addressed by `uv` (2 per vertex): the area-weighted
/// dP/du of the triangles, made orthogonal to the normal, with w = +1 where dP/dv runs along
/// cross(normal, tangent) and -1 where against it (glTF's bitangent = cross(N, T) w).
/// Where dP/du vanishes, any unit vector orthogonal to the normal.
std::vector<float> Tangents(const std::vector<float>& positions,
  const std::vector<float>& normals,
  const std::vector<float>& uv,
  const std::vector<std::uint32_t>& indices)
{
  const std::size_t n = positions.size() / 3;
  std::vector<glm::dvec3> du(n, glm::dvec3(0.0)), dv(n, glm::dvec3(0.0));
  auto p = [&](std::uint32_t i)
  { return glm::dvec3(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]); };
  auto t = [&](std::uint32_t i) { return glm::dvec2(uv[2 * i], uv[2 * i + 1]); };
  for (std::size_t k = 0; k + 2 < indices.size(); k += 3)
  {
    const std::uint32_t a = indices[k], b = indices[k + 1], c = indices[k + 2];
    const glm::dvec3 e1 = p(b) - p(a), e2 = p(c) - p(a);
    const glm::dvec2 s1 = t(b) - t(a), s2 = t(c) - t(a);
    const double det = s1.x * s2.y - s2.x * s1.y;
    if (std::fabs(det) < 1e-300)
    {
      continue;
    }
    // Weighted by the triangle's area: |e1 x e2| / |det| times the unit-free derivatives.
    const double area = glm::length(glm::cross(e1, e2));
    const glm::dvec3 pu = (e1 * s2.y - e2 * s1.y) / det;
    const glm::dvec3 pv = (e2 * s1.x - e1 * s2.x) / det;
    const double lu = glm::length(pu), lv = glm::length(pv);
    for (std::uint32_t v : { a, b, c })
    {
      if (lu > 0.0 && std::isfinite(lu))
      {
        du[v] += area * pu / lu;
      }
      if (lv > 0.0 && std::isfinite(lv))
      {
        dv[v] += area * pv / lv;
      }
    }
  }
  std::vector<float> out(4 * n);
  for (std::size_t v = 0; v < n; ++v)
  {
    const glm::dvec3 normal(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
    glm::dvec3 tangent = du[v] - glm::dot(du[v], normal) * normal;
    double len = glm::length(tangent);
    if (!(len > 1e-12) || !std::isfinite(len))
    {
      // Any direction in the tangent plane: the axis least aligned with the normal.
      const glm::dvec3 a = std::fabs(normal.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
      tangent = a - glm::dot(a, normal) * normal;
      len = glm::length(tangent);
    }
    tangent /= len;
    const double w = glm::dot(glm::cross(normal, tangent), dv[v]) < 0.0 ? -1.0 : 1.0;
    out[4 * v + 0] = static_cast<float>(tangent.x);
    out[4 * v + 1] = static_cast<float>(tangent.y);
    out[4 * v + 2] = static_cast<float>(tangent.z);
    out[4 * v + 3] = static_cast<float>(w);
  }
  return out;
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

/// A primitive's skin before merging: per point (bark: per input point; leaves: per vertex),
/// what the merge's displacement check skins with every bone.
struct RestSkin
{
  std::vector<glm::vec3> Points;
  std::vector<int> BoneIds;       // 4 per point
  std::vector<float> BoneWeights; // 4 per point
};

/// The input's points and their four bones and weights (ids in [-1, bones): the caller
/// checks TreePointBones).
RestSkin ReadPointSkin(vtkPolyData* input, vtkDataArray* ids, vtkDataArray* weights)
{
  const vtkIdType numPoints = input->GetNumberOfPoints();
  RestSkin skin;
  skin.Points.resize(static_cast<std::size_t>(numPoints));
  skin.BoneIds.resize(static_cast<std::size_t>(4 * numPoints));
  skin.BoneWeights.resize(static_cast<std::size_t>(4 * numPoints));
  for (vtkIdType i = 0; i < numPoints; ++i)
  {
    double p[3];
    input->GetPoint(i, p);
    skin.Points[static_cast<std::size_t>(i)] = glm::vec3(p[0], p[1], p[2]);
    for (int k = 0; k < 4; ++k)
    {
      skin.BoneIds[static_cast<std::size_t>(4 * i + k)] = static_cast<int>(ids->GetComponent(i, k));
      skin.BoneWeights[static_cast<std::size_t>(4 * i + k)] =
        static_cast<float>(weights->GetComponent(i, k));
    }
  }
  return skin;
}

/// The corners of `polys`, triangles (validated).
std::vector<std::array<vtkIdType, 3>> ReadTriangles(vtkCellArray* polys)
{
  std::vector<std::array<vtkIdType, 3>> triangles(
    static_cast<std::size_t>(polys->GetNumberOfCells()));
  vtkIdType npts = 0;
  const vtkIdType* pts = nullptr;
  vtkIdType t = 0;
  for (polys->InitTraversal(); polys->GetNextCell(npts, pts); ++t)
  {
    triangles[static_cast<std::size_t>(t)] = { pts[0], pts[1], pts[2] };
  }
  return triangles;
}

/// Area-weighted vertex normals (unnormalised), for a mesh that has none.
std::vector<glm::dvec3> AreaWeightedNormals(const std::vector<glm::vec3>& points,
  const std::vector<std::array<vtkIdType, 3>>& triangles)
{
  std::vector<glm::dvec3> sum(points.size(), glm::dvec3(0.0));
  for (const auto& tri : triangles)
  {
    const glm::dvec3 a(points[static_cast<std::size_t>(tri[0])]);
    const glm::dvec3 b(points[static_cast<std::size_t>(tri[1])]);
    const glm::dvec3 c(points[static_cast<std::size_t>(tri[2])]);
    const glm::dvec3 n = glm::cross(b - a, c - a);
    for (int k = 0; k < 3; ++k)
    {
      sum[static_cast<std::size_t>(tri[static_cast<std::size_t>(k)])] += n;
    }
  }
  return sum;
}

/// `n` as the float triple a primitive stores: unit length, +z where it has none.
std::array<float, 3> UnitNormal(glm::dvec3 n)
{
  const double len = glm::length(n);
  n = len > 0.0 && std::isfinite(len) ? n / len : glm::dvec3(0.0, 0.0, 1.0);
  return { static_cast<float>(n.x), static_cast<float>(n.y), static_cast<float>(n.z) };
}

/// Appends a vertex's four merged joints and weights to `prim`.
void AppendJoints(SkinnedPrimitive& prim,
  const int* ids,
  const float* weights,
  const std::vector<int>& boneJoint)
{
  std::array<std::uint16_t, 4> j;
  std::array<float, 4> w;
  treeremodel::JointWeights(ids, weights, 4, boneJoint, j, w);
  prim.Joints.insert(prim.Joints.end(), j.begin(), j.end());
  prim.Weights.insert(prim.Weights.end(), w.begin(), w.end());
}

/// The largest distance, over `prim`'s vertices, between skinning by every bone (`poses`)
/// and by the merged joints (`skin`); `worst` is the largest so far. Bark vertices copy input
/// points (`source`); leaf vertices are the rest skin's points in order (`source` null).
double MergeDisplacement(const SkinnedPrimitive& prim,
  const std::vector<vtkIdType>* source,
  const RestSkin& rest,
  const std::vector<treeremodel::BonePose>& poses,
  const std::vector<treeremodel::BonePose>& skin,
  double worst)
{
  const std::size_t nv = prim.VertexCount();
  std::vector<double> distance(nv, 0.0);
  vtkSMPTools::For(0,
    static_cast<vtkIdType>(nv),
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType v = begin; v < end; ++v)
      {
        const auto u = static_cast<std::size_t>(v);
        const auto src = source ? static_cast<std::size_t>((*source)[u]) : u;
        const glm::vec3 p = rest.Points[src];
        const glm::vec3 a =
          treeremodel::SkinPoint(p, &rest.BoneIds[4 * src], &rest.BoneWeights[4 * src], 4, poses);
        const glm::vec3 b = SkinByJoints(p, &prim.Joints[4 * u], &prim.Weights[4 * u], skin);
        distance[u] = glm::distance(glm::dvec3(a), glm::dvec3(b));
      }
    });
  for (double d : distance)
  {
    worst = std::max(worst, d);
  }
  return worst;
}

/// A PNG image in the buffer, its texture and sampler: the texture's index, -1 on failure.
int AddTexture(tinygltf::Model& model,
  BufferBuilder& buffer,
  vtkImageData* image,
  const std::string& name,
  int wrap)
{
  const std::vector<unsigned char> png = EncodePNG(image);
  if (png.empty())
  {
    return -1;
  }
  tinygltf::Image gltfImage;
  gltfImage.name = name;
  gltfImage.mimeType = "image/png";
  gltfImage.bufferView = buffer.AddView(png.data(), png.size(), -1);
  model.images.push_back(gltfImage);
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = sampler.wrapT = wrap;
  model.samplers.push_back(sampler);
  tinygltf::Texture texture;
  texture.name = name;
  texture.source = static_cast<int>(model.images.size() - 1);
  texture.sampler = static_cast<int>(model.samplers.size() - 1);
  model.textures.push_back(texture);
  return static_cast<int>(model.textures.size() - 1);
}

/// A baked normal map as an RGB image, its row j in the map's row j from the top.
vtkSmartPointer<vtkImageData> NormalMapImage(const treeremodel::NormalMap& normals)
{
  const std::vector<std::uint8_t> rgb = treeremodel::EncodeNormalMap(normals);
  vtkNew<vtkImageData> image;
  image->SetDimensions(normals.Width, normals.Height, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* texels = static_cast<unsigned char*>(image->GetScalarPointer());
  const auto rowBytes = static_cast<std::size_t>(3 * normals.Width);
  for (int j = 0; j < normals.Height; ++j) // map row j is the PNG's row j: VTK's H-1-j
  {
    std::memcpy(texels + static_cast<std::size_t>(normals.Height - 1 - j) * rowBytes,
      rgb.data() + static_cast<std::size_t>(j) * rowBytes,
      rowBytes);
  }
  return image;
}

/// `prim`'s attributes and indices in the buffer, with the smallest index types that hold them.
tinygltf::Primitive AddPrimitive(BufferBuilder& buffer,
  const SkinnedPrimitive& prim,
  std::size_t numJoints)
{
  tinygltf::Primitive p;
  p.mode = TINYGLTF_MODE_TRIANGLES;
  p.material = prim.Material;
  auto attribute = [&](const std::vector<float>& values, int type, int components, bool bounds)
  {
    return buffer.AddArray(values,
      TINYGLTF_COMPONENT_TYPE_FLOAT,
      type,
      components,
      TINYGLTF_TARGET_ARRAY_BUFFER,
      bounds);
  };
  p.attributes["POSITION"] = attribute(prim.Positions, TINYGLTF_TYPE_VEC3, 3, true);
  p.attributes["NORMAL"] = attribute(prim.Normals, TINYGLTF_TYPE_VEC3, 3, false);
  p.attributes["TEXCOORD_0"] = attribute(prim.TexCoords, TINYGLTF_TYPE_VEC2, 2, false);
  if (!prim.Tangents.empty())
  {
    p.attributes["TANGENT"] = attribute(prim.Tangents, TINYGLTF_TYPE_VEC4, 4, false);
  }
  if (!prim.TexCoords1.empty())
  {
    p.attributes["TEXCOORD_1"] = attribute(prim.TexCoords1, TINYGLTF_TYPE_VEC2, 2, false);
  }
  if (numJoints <= 256)
  {
    std::vector<std::uint8_t> small(prim.Joints.begin(), prim.Joints.end());
    p.attributes["JOINTS_0"] = buffer.AddArray(small,
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE,
      TINYGLTF_TYPE_VEC4,
      4,
      TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  else
  {
    p.attributes["JOINTS_0"] = buffer.AddArray(prim.Joints,
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
      TINYGLTF_TYPE_VEC4,
      4,
      TINYGLTF_TARGET_ARRAY_BUFFER);
  }
  p.attributes["WEIGHTS_0"] = attribute(prim.Weights, TINYGLTF_TYPE_VEC4, 4, false);
  if (prim.VertexCount() <= 65535)
  {
    std::vector<std::uint16_t> small(prim.Indices.begin(), prim.Indices.end());
    p.indices = buffer.AddArray(small,
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT,
      TINYGLTF_TYPE_SCALAR,
      1,
      TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }
  else
  {
    p.indices = buffer.AddArray(prim.Indices,
      TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT,
      TINYGLTF_TYPE_SCALAR,
      1,
      TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER);
  }
  return p;
}

// One tree's nodes, from its first (one tree: 0): the mesh, the skeleton root, joint j.
constexpr int FirstJointNode = 2;

/// The names and placement of one tree's nodes and skin (one tree: these defaults).
struct SkeletonNodes
{
  std::string Mesh = "Tree";
  std::string Root = "TreeSkeleton";
  std::string Skin = "TreeSkin";
  int MeshIndex = 0;
  std::vector<double> Matrix; // the root's, column-major; empty: none
};

/// The mesh node, the skeleton's root and one node per joint at its rest translation, and
/// the skin with its inverse bind matrices (translations to the joints' bone starts; written
/// where `inverseBind` is -1, which then holds their accessor, else shared). Returns the
/// first joint's node.
int AddSkeleton(tinygltf::Model& model,
  BufferBuilder& buffer,
  const treeremodel::BoneTable& bones,
  const treeremodel::JointMerge& merge,
  const std::vector<treeremodel::JointTransform>& restLocal,
  const SkeletonNodes& names,
  int& inverseBind)
{
  const std::size_t numJoints = merge.JointBone.size();
  const int rootIndex = static_cast<int>(model.nodes.size()) + 1;
  const int firstJoint = rootIndex + 1;
  tinygltf::Node meshNode;
  meshNode.name = names.Mesh;
  meshNode.mesh = names.MeshIndex;
  meshNode.skin = static_cast<int>(model.skins.size());
  model.nodes.push_back(meshNode);
  tinygltf::Node rootNode;
  rootNode.name = names.Root;
  rootNode.matrix = names.Matrix;
  model.nodes.push_back(rootNode);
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
    const int parentNode = p < 0 ? rootIndex : firstJoint + p;
    model.nodes[static_cast<std::size_t>(parentNode)].children.push_back(
      firstJoint + static_cast<int>(j));
  }
  tinygltf::Skin skin;
  skin.name = names.Skin;
  skin.skeleton = rootIndex;
  std::vector<float> matrices(16 * numJoints, 0.0f);
  for (std::size_t j = 0; j < numJoints; ++j)
  {
    const glm::vec3 s = bones.Start[static_cast<std::size_t>(merge.JointBone[j])];
    float* m = &matrices[16 * j]; // column-major
    m[0] = m[5] = m[10] = m[15] = 1.0f;
    m[12] = -s.x;
    m[13] = -s.y;
    m[14] = -s.z;
    skin.joints.push_back(firstJoint + static_cast<int>(j));
  }
  if (inverseBind < 0)
  {
    inverseBind =
      buffer.AddArray(matrices, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_MAT4, 16, -1);
  }
  skin.inverseBindMatrices = inverseBind;
  model.skins.push_back(skin);
  return firstJoint;
}

/// One skeleton's wind clip in `animation` (its joints' nodes from `firstJoint`): every
/// joint's rotation at every keyframe, and translations only for the joints whose local
/// translation moves beyond float noise (`noise`, world units). The keyframe times are
/// written where `input` is -1, which then holds their accessor, else shared.
void AddWindChannels(tinygltf::Animation& animation,
  BufferBuilder& buffer,
  int& input,
  const std::vector<float>& times,
  const std::vector<std::vector<treeremodel::JointTransform>>& frames,
  const std::vector<treeremodel::JointTransform>& restLocal,
  double noise,
  int firstJoint)
{
  const std::size_t numJoints = restLocal.size();
  if (input < 0)
  {
    input =
      buffer.AddArray(times, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_SCALAR, 1, -1, true);
  }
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
  std::vector<std::size_t> moving;
  for (std::size_t j = 0; j < numJoints; ++j)
  {
    for (std::size_t f = 0; f < nf; ++f)
    {
      if (glm::distance(frames[f][j].Translation, restLocal[j].Translation) > noise)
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
  // One sampler and channel per joint and path; the accessors slice the shared views.
  auto channel = [&](int view, std::size_t slice, int type, std::size_t joint, const char* path)
  {
    const std::size_t components = type == TINYGLTF_TYPE_VEC4 ? 4 : 3;
    tinygltf::AnimationSampler sampler;
    sampler.input = input;
    sampler.output = buffer.AddAccessor(
      view, components * sizeof(float) * nf * slice, TINYGLTF_COMPONENT_TYPE_FLOAT, nf, type);
    sampler.interpolation = "LINEAR";
    animation.samplers.push_back(sampler);
    tinygltf::AnimationChannel c;
    c.sampler = static_cast<int>(animation.samplers.size() - 1);
    c.target_node = firstJoint + static_cast<int>(joint);
    c.target_path = path;
    animation.channels.push_back(c);
  };
  for (std::size_t j = 0; j < numJoints; ++j)
  {
    channel(rotationView, j, TINYGLTF_TYPE_VEC4, j, "rotation");
  }
  for (std::size_t m = 0; m < moving.size(); ++m)
  {
    channel(translationView, m, TINYGLTF_TYPE_VEC3, moving[m], "translation");
  }
}

/// The length of `data`'s bounding box diagonal.
double BoundsDiagonal(vtkDataSet* data)
{
  double b[6];
  data->GetBounds(b);
  const double dx = b[1] - b[0], dy = b[3] - b[2], dz = b[5] - b[4];
  return std::sqrt(dx * dx + dy * dy + dz * dz);
}
} // namespace

vtkTreeGLTFWriter::vtkTreeGLTFWriter()
  : WindAnimator(vtkSmartPointer<vtkWindAnimator>::New())
{
  this->SetNumberOfInputPorts(2);
}

vtkTreeGLTFWriter::~vtkTreeGLTFWriter()
{
  this->SetFileName(nullptr);
  this->SetLeafTexture(nullptr);
  this->SetDisplacementMap(nullptr);
}

void vtkTreeGLTFWriter::SetLeavesConnection(vtkAlgorithmOutput* output)
{
  this->SetInputConnection(1, output);
}

void vtkTreeGLTFWriter::SetLeavesData(vtkDataObject* leaves)
{
  this->SetInputData(1, leaves);
}

vtkCxxSetObjectMacro(vtkTreeGLTFWriter, LeafTexture, vtkImageData);
vtkCxxSetObjectMacro(vtkTreeGLTFWriter, DisplacementMap, vtkImageData);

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

int vtkTreeGLTFWriter::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPartitionedDataSetCollection");
  if (port == 1)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

struct vtkTreeGLTFWriter::ModelFile
{
  tinygltf::Model Model;
  BufferBuilder Buffer{ Model };
};

struct vtkTreeGLTFWriter::Keyframes
{
  std::vector<float> Times;
  std::vector<std::vector<treeremodel::JointTransform>> Frames; // per keyframe, per joint
};

/// What WriteData's steps hand on to each other: one tree's (a forest's source's) mesh.
struct vtkTreeGLTFWriter::ExportState
{
  explicit ExportState(ModelFile& file)
    : Model(file.Model)
    , Buffer(file.Buffer)
  {
  }
  vtkPolyData* Input = nullptr;
  vtkPolyData* Leaves = nullptr;
  treeremodel::BoneTable Bones;
  treeremodel::JointMerge Merge;
  RestSkin BarkRest; // per input point
  RestSkin LeafRest; // per leaf vertex
  SkinnedPrimitive Bark;
  SkinnedPrimitive LeafCards;
  std::vector<vtkIdType> SourcePointIds, LeafSourcePointIds; // per bark / leaf vertex
  std::vector<treeremodel::JointTransform> RestLocal;
  Keyframes Clip;
  tinygltf::Model& Model;
  BufferBuilder& Buffer;
  std::string Error;
  vtkIdType SourceId = -1; // a forest's TreeSourceId
  int Block = -1;          // a forest's block it was read from
  std::string BlockName;   // and that block's name
  std::size_t NumberOfJoints() const { return this->Merge.JointBone.size(); }
  bool HasLeaves() const { return !this->LeafCards.Indices.empty(); }
};

/// One present tree of a forest.
struct vtkTreeGLTFWriter::ForestInstance
{
  unsigned int Block = 0;
  std::string Name;
  vtkPolyData* Tree = nullptr;
  vtkPolyData* Leaves = nullptr;
  vtkIdType SourceId = -1;
  std::vector<double> Matrix; // TreePlacement, column-major; empty: the identity
  std::size_t Source = 0;     // its mesh
  Keyframes Clip;
};

void vtkTreeGLTFWriter::Fail(const std::string& message, unsigned long code)
{
  vtkErrorMacro(<< this->FailPrefix << message);
  this->SetErrorCode(code);
}

const std::vector<vtkIdType>& vtkTreeGLTFWriter::GetSourcePointIds(int mesh) const
{
  static const std::vector<vtkIdType> none;
  return mesh >= 0 && static_cast<std::size_t>(mesh) < this->MeshSourcePointIds.size()
    ? this->MeshSourcePointIds[static_cast<std::size_t>(mesh)]
    : none;
}

int vtkTreeGLTFWriter::GetMeshBlock(int mesh) const
{
  return mesh >= 0 && static_cast<std::size_t>(mesh) < this->MeshBlocks.size()
    ? this->MeshBlocks[static_cast<std::size_t>(mesh)]
    : -1;
}

void vtkTreeGLTFWriter::WriteData()
{
  this->NumberOfJoints = this->NumberOfMergedBranches = this->NumberOfKeyframes = 0;
  this->NumberOfVertices = this->NumberOfTriangles = 0;
  this->MergeDisplacementRest = this->MergeDisplacementClip = 0.0;
  this->SourcePointIds.clear();
  this->NumberOfLeafVertices = this->NumberOfLeafTriangles = 0;
  this->LeafSourcePointIds.clear();
  this->NumberOfMeshes = this->NumberOfInstances = 0;
  this->MeshSourcePointIds.clear();
  this->MeshBlocks.clear();
  this->FailPrefix.clear();
  const std::string file = this->FileName ? this->FileName : "";
  if (file.empty())
  {
    this->Fail("No FileName to write the glTF file to.", vtkErrorCode::NoFileNameError);
    return;
  }
  if (auto* forest = vtkPartitionedDataSetCollection::SafeDownCast(this->GetInput()))
  {
    this->WriteForest(forest, file);
    return;
  }
  vtkDataObject* leafData = this->ExportLeaves && this->GetNumberOfInputConnections(1) > 0
    ? this->GetInputDataObject(1, 0)
    : nullptr;
  if (leafData && !vtkPolyData::SafeDownCast(leafData))
  {
    this->Fail("The leaves (port 1) are a forest but the input is one tree: give both as "
               "forests or both as trees. Nothing written.",
      vtkErrorCode::UserError);
    return;
  }
  ModelFile out;
  ExportState state(out);
  if (!this->ReadSkeleton(state, vtkPolyData::SafeDownCast(this->GetInput())))
  {
    return;
  }
  this->UpdateProgress(0.1);
  this->BuildBark(state);
  if (!this->BuildLeaves(state, vtkPolyData::SafeDownCast(leafData)))
  {
    return;
  }
  this->SourcePointIds = state.SourcePointIds;
  this->LeafSourcePointIds = state.LeafSourcePointIds;
  this->UpdateProgress(0.3);
  state.RestLocal = treeremodel::JointLocalTransforms(state.Bones, state.Merge, {});
  if (this->AnimationDuration > 0.0 && !this->SampleWindClip(state, state.Input, state.Clip))
  {
    return;
  }

  tinygltf::Model& model = state.Model;
  model.asset.version = "2.0";
  model.asset.generator = "TreeRemodel vtkTreeGLTFWriter";
  if (!this->AddBarkMaterial(state) || !this->AddLeafMaterial(state))
  {
    return;
  }
  tinygltf::Mesh mesh;
  mesh.name = "Tree";
  mesh.primitives.push_back(AddPrimitive(state.Buffer, state.Bark, state.NumberOfJoints()));
  if (state.HasLeaves())
  {
    mesh.primitives.push_back(AddPrimitive(state.Buffer, state.LeafCards, state.NumberOfJoints()));
  }
  model.meshes.push_back(mesh);
  int inverseBind = -1;
  AddSkeleton(
    model, state.Buffer, state.Bones, state.Merge, state.RestLocal, SkeletonNodes(), inverseBind);
  if (!state.Clip.Frames.empty())
  {
    tinygltf::Animation animation;
    animation.name = "Wind";
    int input = -1;
    AddWindChannels(animation,
      state.Buffer,
      input,
      state.Clip.Times,
      state.Clip.Frames,
      state.RestLocal,
      1e-6 * BoundsDiagonal(state.Input),
      FirstJointNode);
    model.animations.push_back(animation);
  }
  state.Buffer.Finish();
  tinygltf::Scene scene;
  scene.name = "Tree";
  scene.nodes = { 0, 1 };
  model.scenes.push_back(scene);
  model.defaultScene = 0;
  this->UpdateProgress(0.9);
  this->WriteModel(out, file);
}

bool vtkTreeGLTFWriter::ReadSkeleton(ExportState& state, vtkPolyData* input)
{
  if (!input || input->GetNumberOfPolys() == 0)
  {
    this->Fail("The input has no triangles: nothing to write.", vtkErrorCode::UserError);
    return false;
  }
  vtkPointData* pd = input->GetPointData();
  vtkFieldData* fd = input->GetFieldData();
  if (!pd->GetArray(treeremodel::arrays::BoneIds) ||
    !pd->GetArray(treeremodel::arrays::BoneWeights) ||
    !fd->GetArray(treeremodel::arrays::BoneStart))
  {
    this->Fail("The input is not a remodelled tree (no point BoneIds/BoneWeights or field "
               "BoneStart: no skin to write); remodel it first (vtkTreeRemodeler, "
               "tree-remodel remodel --mesh). Nothing written.",
      vtkErrorCode::UserError);
    return false;
  }
  if (!treeremodel::ValidateRemodelledTree(input,
        treeremodel::TreePoints | treeremodel::TreeTriangles | treeremodel::TreeAttributeSizes |
          treeremodel::TreePointBones | treeremodel::TreeTextureCoordinates |
          treeremodel::TreeNormals | treeremodel::TreeBoneHierarchy,
        state.Error) ||
    !treeremodel::BoneTableFromFieldData(fd, state.Bones, state.Error))
  {
    this->Fail("Invalid input: " + state.Error + ". Nothing written.", vtkErrorCode::UserError);
    return false;
  }
  const auto numBones = static_cast<int>(state.Bones.size());
  if (numBones == 0)
  {
    this->Fail("The input has no bones. Nothing written.", vtkErrorCode::UserError);
    return false;
  }
  // JOINTS_0 is at most 16-bit: a bigger skeleton must be merged.
  const int cap = this->MaxJoints > 0 ? this->MaxJoints : 65536;
  if (this->MaxJoints == 0 && numBones > cap)
  {
    this->Fail("The tree has " + std::to_string(numBones) +
        " bones; glTF's JOINTS_0 holds at most 65536 joints: set MaxJoints (--max-joints) to " +
        "merge the smallest branches. Nothing written.",
      vtkErrorCode::UserError);
    return false;
  }
  state.Merge = treeremodel::MergeJoints(state.Bones, cap);
  if (!state.Merge.Error.empty())
  {
    this->Fail(
      "Cannot fit the skin: " + state.Merge.Error + ". Nothing written.", vtkErrorCode::UserError);
    return false;
  }
  state.Input = input;
  this->NumberOfJoints = static_cast<int>(state.NumberOfJoints());
  this->NumberOfMergedBranches = state.Merge.MergedBranches;
  return true;
}

void vtkTreeGLTFWriter::BuildBark(ExportState& state)
{
  vtkPolyData* input = state.Input;
  vtkPointData* pd = input->GetPointData();
  const vtkIdType numPoints = input->GetNumberOfPoints();
  vtkDataArray* tcoords =
    pd->GetTCoords() ? pd->GetTCoords() : pd->GetArray(treeremodel::arrays::TextureCoordinates);
  vtkDataArray* pointBranch = pd->GetArray(treeremodel::arrays::BranchId);
  vtkDataArray* normals = pd->GetNormals();
  state.BarkRest = ReadPointSkin(input,
    pd->GetArray(treeremodel::arrays::BoneIds),
    pd->GetArray(treeremodel::arrays::BoneWeights));
  const RestSkin& rest = state.BarkRest;
  const treeremodel::BoneTable& bones = state.Bones;
  // v in world units: the wrapper writes arc length / the branch's root width.
  std::map<int, double> branchRootWidth;
  for (std::size_t k = 0; k < bones.size(); ++k)
  {
    branchRootWidth.emplace(bones.Branch[k], bones.BranchRootWidth[k]);
  }
  auto vScale = [&](vtkIdType i)
  {
    int branch = -1;
    if (pointBranch && pointBranch->GetNumberOfComponents() == 1)
    {
      treeremodel::IntFromValue(pointBranch->GetComponent(i, 0), branch); // unchecked array
    }
    else
    {
      const int b = rest.BoneIds[static_cast<std::size_t>(4 * i)];
      branch = b >= 0 ? bones.Branch[static_cast<std::size_t>(b)] : -1;
    }
    const auto it = branchRootWidth.find(branch);
    return it == branchRootWidth.end() ? 1.0 : it->second;
  };
  const std::vector<std::array<vtkIdType, 3>> triangles = ReadTriangles(input->GetPolys());
  const auto numTriangles = static_cast<vtkIdType>(triangles.size());
  std::vector<glm::dvec3> vertexNormal(static_cast<std::size_t>(numPoints));
  if (normals)
  {
    for (vtkIdType i = 0; i < numPoints; ++i)
    {
      double n[3];
      normals->GetTuple(i, n);
      vertexNormal[static_cast<std::size_t>(i)] = glm::dvec3(n[0], n[1], n[2]);
    }
  }
  else
  {
    vertexNormal = AreaWeightedNormals(rest.Points, triangles);
  }

  SkinnedPrimitive& bark = state.Bark;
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
    v = static_cast<std::int64_t>(state.SourcePointIds.size());
    state.SourcePointIds.push_back(i);
    const glm::vec3 p = rest.Points[static_cast<std::size_t>(i)];
    bark.Positions.insert(bark.Positions.end(), { p.x, p.y, p.z });
    const std::array<float, 3> n = UnitNormal(vertexNormal[static_cast<std::size_t>(i)]);
    bark.Normals.insert(bark.Normals.end(), n.begin(), n.end());
    bark.TexCoords.insert(
      bark.TexCoords.end(), { uv.x, static_cast<float>(static_cast<double>(uv.y) * vScale(i)) });
    if (this->BakeNormalMap) // the displacement map's own address, as the mapper reads it
    {
      bark.TexCoords1.insert(bark.TexCoords1.end(), { uv.x, uv.y });
    }
    const auto o = static_cast<std::size_t>(4 * i);
    AppendJoints(bark, &rest.BoneIds[o], &rest.BoneWeights[o], state.Merge.BoneJoint);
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
  if (this->BakeNormalMap) // a normal map needs a tangent frame; the validator wants it given
  {
    bark.Tangents = Tangents(bark.Positions, bark.Normals, bark.TexCoords1, bark.Indices);
  }
}

bool vtkTreeGLTFWriter::CheckLeaves(vtkPolyData* leaves, ExportState& state)
{
  vtkPointData* lpd = leaves->GetPointData();
  vtkDataArray* leafStart = leaves->GetFieldData()->GetArray(treeremodel::arrays::BoneStart);
  if (!lpd->GetArray(treeremodel::arrays::BoneIds) ||
    !lpd->GetArray(treeremodel::arrays::BoneWeights) || !leafStart)
  {
    this->Fail("The leaves are not hung on the bones (no point BoneIds/BoneWeights or field "
               "BoneStart): attach them first (vtkTreeRemodeler's port 2, vtkLeafAttacher). "
               "Nothing written.",
      vtkErrorCode::UserError);
    return false;
  }
  if (!treeremodel::ValidateRemodelledTree(leaves,
        treeremodel::TreePoints | treeremodel::TreePointBones | treeremodel::TreeNormals |
          treeremodel::TreeBoneHierarchy,
        state.Error))
  {
    this->Fail("Invalid leaves: " + state.Error + ". Nothing written.", vtkErrorCode::UserError);
    return false;
  }
  // The leaves' weights index the mesh's bones: the tables must be the same.
  const auto numBones = static_cast<int>(state.Bones.size());
  bool sameBones = leafStart->GetNumberOfTuples() == numBones;
  for (int b = 0; sameBones && b < numBones; ++b)
  {
    double s[3];
    leafStart->GetTuple(b, s);
    const glm::vec3 d =
      glm::vec3(s[0], s[1], s[2]) - state.Bones.Start[static_cast<std::size_t>(b)];
    sameBones =
      glm::length(d) <= 1e-6f * static_cast<float>(1.0 + glm::length(glm::vec3(s[0], s[1], s[2])));
  }
  if (!sameBones)
  {
    this->Fail("The leaves hang on another skeleton (" +
        std::to_string(leafStart->GetNumberOfTuples()) + " bones, the mesh has " +
        std::to_string(numBones) +
        ", or their starts differ): attach them to this mesh. Nothing written.",
      vtkErrorCode::UserError);
    return false;
  }
  return true;
}

bool vtkTreeGLTFWriter::BuildLeaves(ExportState& state, vtkPolyData* leaves)
{
  SkinnedPrimitive& leafCards = state.LeafCards;
  leafCards.Material = 1;
  state.Leaves = leaves;
  if (!leaves || leaves->GetNumberOfPolys() == 0)
  {
    return true;
  }
  if (!this->CheckLeaves(leaves, state))
  {
    return false;
  }
  vtkPointData* lpd = leaves->GetPointData();
  vtkDataArray* leafIds = lpd->GetArray(treeremodel::arrays::BoneIds);
  vtkDataArray* leafWeights = lpd->GetArray(treeremodel::arrays::BoneWeights);
  vtkDataArray* leafNormals =
    lpd->GetNormals() ? lpd->GetNormals() : lpd->GetArray(treeremodel::arrays::Normals);
  vtkDataArray* leafUV =
    lpd->GetTCoords() ? lpd->GetTCoords() : lpd->GetArray(treeremodel::arrays::TextureCoordinates);
  if (leafUV && leafUV->GetNumberOfComponents() < 2)
  {
    leafUV = nullptr;
  }
  RestSkin& rest = state.LeafRest;
  std::vector<std::int64_t> leafVertexOf(static_cast<std::size_t>(leaves->GetNumberOfPoints()), -1);
  auto addLeafVertex = [&](vtkIdType i, const glm::dvec3& faceNormal)
  {
    std::int64_t& v = leafVertexOf[static_cast<std::size_t>(i)];
    if (v >= 0)
    {
      return static_cast<std::uint32_t>(v);
    }
    v = static_cast<std::int64_t>(state.LeafSourcePointIds.size());
    state.LeafSourcePointIds.push_back(i);
    double p[3];
    leaves->GetPoint(i, p);
    rest.Points.emplace_back(p[0], p[1], p[2]);
    leafCards.Positions.insert(leafCards.Positions.end(),
      { static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]) });
    glm::dvec3 n = faceNormal;
    if (leafNormals)
    {
      double q[3];
      leafNormals->GetTuple(i, q);
      n = glm::dvec3(q[0], q[1], q[2]);
    }
    const std::array<float, 3> unit = UnitNormal(n);
    leafCards.Normals.insert(leafCards.Normals.end(), unit.begin(), unit.end());
    leafCards.TexCoords.insert(leafCards.TexCoords.end(),
      { leafUV ? static_cast<float>(leafUV->GetComponent(i, 0)) : 0.0f,
        leafUV ? static_cast<float>(leafUV->GetComponent(i, 1)) : 0.0f });
    int idsOf[4];
    float weightsOf[4];
    for (int k = 0; k < 4; ++k)
    {
      idsOf[k] = static_cast<int>(leafIds->GetComponent(i, k)); // TreePointBones
      weightsOf[k] = static_cast<float>(leafWeights->GetComponent(i, k));
      rest.BoneIds.push_back(idsOf[k]);
      rest.BoneWeights.push_back(weightsOf[k]);
    }
    AppendJoints(leafCards, idsOf, weightsOf, state.Merge.BoneJoint);
    return static_cast<std::uint32_t>(v);
  };
  vtkIdType npts = 0;
  const vtkIdType* pts = nullptr;
  vtkCellArray* leafPolys = leaves->GetPolys();
  for (leafPolys->InitTraversal(); leafPolys->GetNextCell(npts, pts);)
  {
    if (npts < 3)
    {
      continue;
    }
    // A card is planar and convex: a fan from its first corner.
    double a[3], b[3], c[3];
    leaves->GetPoint(pts[0], a);
    leaves->GetPoint(pts[1], b);
    leaves->GetPoint(pts[2], c);
    const glm::dvec3 faceNormal =
      glm::cross(glm::dvec3(b[0], b[1], b[2]) - glm::dvec3(a[0], a[1], a[2]),
        glm::dvec3(c[0], c[1], c[2]) - glm::dvec3(a[0], a[1], a[2]));
    for (vtkIdType k = 1; k + 1 < npts; ++k)
    {
      leafCards.Indices.push_back(addLeafVertex(pts[0], faceNormal));
      leafCards.Indices.push_back(addLeafVertex(pts[k], faceNormal));
      leafCards.Indices.push_back(addLeafVertex(pts[k + 1], faceNormal));
    }
  }
  this->NumberOfLeafVertices = static_cast<vtkIdType>(leafCards.VertexCount());
  this->NumberOfLeafTriangles = static_cast<vtkIdType>(leafCards.Indices.size() / 3);
  return true;
}

bool vtkTreeGLTFWriter::SampleWindClip(ExportState& state, vtkPolyData* tree, Keyframes& clip)
{
  const treeremodel::BoneTable& bones = state.Bones;
  const std::size_t numBones = bones.size();
  const double duration = this->AnimationDuration;
  const int steps = std::max(1, static_cast<int>(std::lround(duration * this->FramesPerSecond)));
  // Each keyframe holds every joint's transform: refuse a clip that would not fit in memory.
  if (static_cast<double>(steps + 1) * static_cast<double>(state.NumberOfJoints()) > 1e8)
  {
    this->Fail("A clip of " + std::to_string(steps + 1) + " keyframes x " +
        std::to_string(state.NumberOfJoints()) +
        " joints is too large (at most 1e8): shorten it, lower the keyframe rate or the "
        "joints. Nothing written.",
      vtkErrorCode::UserError);
    return false;
  }
  const treeremodel::JointMerge all = treeremodel::MergeJoints(bones, 0);
  vtkNew<vtkPolyData> copy;
  copy->ShallowCopy(tree); // a forest's instance: its TreePlacement gives its gust phase
  this->WindAnimator->SetInputData(copy);
  auto posesAt = [&](double time, std::vector<treeremodel::BonePose>& poses)
  {
    this->WindAnimator->UpdateTimeStep(time);
    vtkPolyData* posed = this->WindAnimator->GetOutput();
    vtkDataArray* array =
      posed ? posed->GetFieldData()->GetArray(treeremodel::arrays::BonePose) : nullptr;
    return array && treeremodel::BonePosesFromArray(array, numBones, poses, state.Error);
  };
  for (int f = 0; f <= steps; ++f)
  {
    const double t = duration * f / steps;
    std::vector<treeremodel::BonePose> poses;
    if (!posesAt(this->LoopAnimation ? t + duration : t, poses))
    {
      this->WindAnimator->SetInputData(nullptr);
      this->Fail("The wind animator could not pose the tree" +
          (state.Error.empty() ? std::string() : ": " + state.Error) + ". Nothing written.",
        vtkErrorCode::UserError);
      return false;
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
    clip.Frames.push_back(treeremodel::JointLocalTransforms(bones, state.Merge, poses));
    clip.Times.push_back(static_cast<float>(t));
    if (state.Merge.MergedBranches > 0)
    {
      // What the merge costs at this keyframe: the file's skinning against every bone's.
      const std::vector<treeremodel::BonePose> skin =
        treeremodel::JointSkinMatrices(bones, state.Merge, clip.Frames.back());
      this->MergeDisplacementClip = MergeDisplacement(state.Bark,
        &state.SourcePointIds,
        state.BarkRest,
        poses,
        skin,
        this->MergeDisplacementClip);
      if (state.HasLeaves())
      {
        this->MergeDisplacementClip = MergeDisplacement(
          state.LeafCards, nullptr, state.LeafRest, poses, skin, this->MergeDisplacementClip);
      }
    }
    this->UpdateProgress(this->ClipProgress[0] + this->ClipProgress[1] * f / steps);
  }
  this->WindAnimator->SetInputData(nullptr);
  this->NumberOfKeyframes = static_cast<int>(clip.Times.size());
  return true;
}

bool vtkTreeGLTFWriter::AddBarkMaterial(ExportState& state)
{
  tinygltf::Material material;
  material.name = "Bark";
  material.pbrMetallicRoughness.baseColorFactor = {
    this->BarkColor[0], this->BarkColor[1], this->BarkColor[2], 1.0
  };
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.9;
  if (this->BakeNormalMap)
  {
    // The map the mapper displaces with (its built-in bark without one), as RGB.
    treeremodel::refine::DisplacementMap displacement;
    if (this->DisplacementMap)
    {
      if (!treeremodel::DisplacementMapFromImage(this->DisplacementMap, displacement, state.Error))
      {
        this->Fail("Cannot bake the normal map: " + state.Error + ". Nothing written.",
          vtkErrorCode::UserError);
        return false;
      }
    }
    else
    {
      displacement.Width = displacement.Height = 256;
      displacement.Values = treeremodel::refine::BuildBarkMap(256);
    }
    const int texture = AddTexture(state.Model,
      state.Buffer,
      NormalMapImage(treeremodel::BakeNormalMap(displacement, this->DisplacementScale)),
      "BarkNormal",
      TINYGLTF_TEXTURE_WRAP_REPEAT);
    if (texture < 0)
    {
      this->Fail(
        "Cannot encode the bark normal map as PNG. Nothing written.", vtkErrorCode::UserError);
      return false;
    }
    material.normalTexture.index = texture;
    material.normalTexture.texCoord = 1;
  }
  state.Model.materials.push_back(material);
  return true;
}

bool vtkTreeGLTFWriter::AddLeafMaterial(ExportState& state)
{
  if (!state.HasLeaves())
  {
    return true;
  }
  tinygltf::Material leafMaterial;
  leafMaterial.name = "Leaf";
  leafMaterial.doubleSided = true; // cards are seen from both sides
  leafMaterial.pbrMetallicRoughness.metallicFactor = 0.0;
  leafMaterial.pbrMetallicRoughness.roughnessFactor = 0.7;
  leafMaterial.pbrMetallicRoughness.baseColorFactor = {
    this->LeafColor[0], this->LeafColor[1], this->LeafColor[2], 1.0
  };
  vtkImageData* leafImage = this->LeafTexture;
  int leafDims[3] = { 0, 0, 0 };
  if (leafImage)
  {
    leafImage->GetDimensions(leafDims);
  }
  if (leafImage && leafImage->GetPointData()->GetScalars() &&
    leafImage->GetScalarType() == VTK_UNSIGNED_CHAR && leafDims[0] > 0 && leafDims[1] > 0 &&
    leafDims[2] == 1)
  {
    const int texture = AddTexture(state.Model,
      state.Buffer,
      FlippedRows(leafImage),
      "Leaf",
      TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
    if (texture < 0)
    {
      this->Fail(
        "Cannot encode the leaf texture as PNG. Nothing written.", vtkErrorCode::UserError);
      return false;
    }
    leafMaterial.pbrMetallicRoughness.baseColorTexture.index = texture;
    leafMaterial.pbrMetallicRoughness.baseColorFactor = { 1.0, 1.0, 1.0, 1.0 };
    if (leafImage->GetNumberOfScalarComponents() == 4 ||
      leafImage->GetNumberOfScalarComponents() == 2)
    {
      leafMaterial.alphaMode = "MASK"; // the leaf's outline, as the CLI's alpha test
      leafMaterial.alphaCutoff = 0.5;
    }
  }
  else if (leafImage)
  {
    vtkWarningMacro(<< "LeafTexture is not a 2D 8-bit image: leaves written with LeafColor.");
  }
  state.Model.materials.push_back(leafMaterial);
  return true;
}

void vtkTreeGLTFWriter::WriteModel(ModelFile& model, const std::string& file)
{
  const bool binary = this->Binary == 1 || (this->Binary == -1 && !EndsWith(file, ".gltf"));
  tinygltf::TinyGLTF gltf;
  std::ofstream out(file, std::ios::binary | std::ios::trunc);
  if (!out)
  {
    this->Fail("Cannot write " + file + ": " + std::strerror(errno) + ".",
      vtkErrorCode::CannotOpenFileError);
    return;
  }
  bool written = gltf.WriteGltfSceneToStream(&model.Model, out, false, binary);
  out.close();
  if (!written || !out)
  {
    std::remove(file.c_str()); // no half-written file
    this->Fail("Cannot write " + file + " (disk full?).", vtkErrorCode::OutOfDiskSpaceError);
  }
}

namespace
{
/// `tree`'s TreePlacement as a glTF node matrix (column-major; empty: none or the identity).
/// False, with `error`, where it is not 16 finite values of a rotation times a positive
/// uniform scale plus a translation (to 1e-6), which glTF's TRS nodes hold exactly.
bool PlacementMatrix(vtkPolyData* tree, std::vector<double>& matrix, std::string& error)
{
  matrix.clear();
  auto* array = vtkDataArray::SafeDownCast(
    tree->GetFieldData()->GetAbstractArray(treeremodel::arrays::TreePlacement));
  if (!array)
  {
    return true;
  }
  if (array->GetNumberOfComponents() != 16 || array->GetNumberOfTuples() != 1)
  {
    error = "TreePlacement must be one tuple of 16 values";
    return false;
  }
  double m[16]; // row-major
  array->GetTuple(0, m);
  glm::dvec3 column[3];
  for (int c = 0; c < 3; ++c)
  {
    column[c] = glm::dvec3(m[c], m[4 + c], m[8 + c]);
  }
  const double scale = glm::length(column[0]);
  bool good = std::all_of(m, m + 16, [](double v) { return std::isfinite(v); }) && scale > 0.0 &&
    m[12] == 0.0 && m[13] == 0.0 && m[14] == 0.0 && m[15] == 1.0 &&
    glm::dot(column[0], glm::cross(column[1], column[2])) > 0.0;
  for (int c = 0; good && c < 3; ++c)
  {
    good = std::fabs(glm::length(column[c]) - scale) <= 1e-6 * scale &&
      std::fabs(glm::dot(column[c], column[(c + 1) % 3])) <= 1e-6 * scale * scale;
  }
  if (!good)
  {
    error = "TreePlacement is not a rotation times a positive uniform scale plus a translation";
    return false;
  }
  bool identity = true;
  for (int k = 0; k < 16; ++k)
  {
    identity = identity && m[k] == (k % 5 == 0 ? 1.0 : 0.0);
  }
  if (!identity)
  {
    matrix.resize(16);
    for (int r = 0; r < 4; ++r)
    {
      for (int c = 0; c < 4; ++c)
      {
        matrix[static_cast<std::size_t>(4 * c + r)] = m[4 * r + c];
      }
    }
  }
  return true;
}

/// Equal arrays: the same object, or the same shape and values.
bool SameValues(vtkDataArray* a, vtkDataArray* b)
{
  if (a == b)
  {
    return true;
  }
  if (!a || !b || a->GetNumberOfTuples() != b->GetNumberOfTuples() ||
    a->GetNumberOfComponents() != b->GetNumberOfComponents())
  {
    return false;
  }
  for (vtkIdType i = 0; i < a->GetNumberOfValues(); ++i)
  {
    if (a->GetVariantValue(i).ToDouble() != b->GetVariantValue(i).ToDouble())
    {
      return false;
    }
  }
  return true;
}

/// Whether two trees can share one mesh: the same points, triangle count and bone starts (the
/// forest remodeler's instances are shallow copies, sharing them all).
bool SameTree(vtkPolyData* a, vtkPolyData* b)
{
  if (a == b)
  {
    return true;
  }
  if (a && b && a->GetNumberOfPoints() == 0 && b->GetNumberOfPoints() == 0)
  {
    return true; // two trees without leaves (a forest may give each its own empty block)
  }
  if (!a || !b || a->GetNumberOfPolys() != b->GetNumberOfPolys() || !a->GetPoints() ||
    !b->GetPoints())
  {
    return false;
  }
  return SameValues(a->GetPoints()->GetData(), b->GetPoints()->GetData()) &&
    SameValues(a->GetFieldData()->GetArray(treeremodel::arrays::BoneStart),
      b->GetFieldData()->GetArray(treeremodel::arrays::BoneStart));
}

/// The block's name (vtkCompositeDataSet::NAME()), else "tree B".
std::string BlockName(vtkPartitionedDataSetCollection* forest, unsigned int block)
{
  vtkInformation* meta = forest->HasMetaData(block) ? forest->GetMetaData(block) : nullptr;
  const char* name = meta && meta->Has(vtkCompositeDataSet::NAME())
    ? meta->Get(vtkCompositeDataSet::NAME())
    : nullptr;
  return name && *name ? std::string(name) : "tree " + std::to_string(block);
}

/// The first tree of `forest`'s block, or null.
vtkPolyData* BlockTree(vtkPartitionedDataSetCollection* forest, unsigned int block)
{
  vtkPartitionedDataSet* partitions = forest && block < forest->GetNumberOfPartitionedDataSets()
    ? forest->GetPartitionedDataSet(block)
    : nullptr;
  return partitions && partitions->GetNumberOfPartitions() > 0
    ? vtkPolyData::SafeDownCast(partitions->GetPartition(0))
    : nullptr;
}

/// A source's mesh name: its file's stem (TreeSource), else the name of its first block.
std::string SourceName(vtkPolyData* tree, const std::string& block)
{
  auto* source = vtkStringArray::SafeDownCast(
    tree->GetFieldData()->GetAbstractArray(treeremodel::arrays::TreeSource));
  std::string path = source && source->GetNumberOfValues() > 0 ? source->GetValue(0) : "";
  path =
    path.substr(path.find_last_of("/\\") == std::string::npos ? 0 : path.find_last_of("/\\") + 1);
  const std::size_t dot = path.find_last_of('.');
  path = dot == std::string::npos || dot == 0 ? path : path.substr(0, dot);
  return path.empty() ? block : path;
}
} // namespace

bool vtkTreeGLTFWriter::CollectInstances(vtkPartitionedDataSetCollection* forest,
  std::vector<ForestInstance>& instances)
{
  vtkDataObject* leafData = this->ExportLeaves && this->GetNumberOfInputConnections(1) > 0
    ? this->GetInputDataObject(1, 0)
    : nullptr;
  auto* leafForest = vtkPartitionedDataSetCollection::SafeDownCast(leafData);
  if (leafData && !leafForest)
  {
    this->Fail("The leaves (port 1) are one tree but the input is a forest: give the "
               "remodeler's leaves forest (its port 2). Nothing written.",
      vtkErrorCode::UserError);
    return false;
  }
  std::vector<std::string> skipped;
  const unsigned int blocks = forest->GetNumberOfPartitionedDataSets();
  for (unsigned int b = 0; b < blocks; ++b)
  {
    ForestInstance instance;
    instance.Block = b;
    instance.Name = BlockName(forest, b);
    instance.Tree = BlockTree(forest, b);
    if (!instance.Tree)
    {
      skipped.push_back(instance.Name);
      continue;
    }
    instance.Leaves = BlockTree(leafForest, b);
    auto* sourceId = vtkDataArray::SafeDownCast(
      instance.Tree->GetFieldData()->GetAbstractArray(treeremodel::arrays::TreeSourceId));
    instance.SourceId = sourceId && sourceId->GetNumberOfValues() == 1
      ? static_cast<vtkIdType>(sourceId->GetComponent(0, 0))
      : -1;
    std::string error;
    if (!PlacementMatrix(instance.Tree, instance.Matrix, error))
    {
      this->Fail("Tree " + instance.Name + " (block " + std::to_string(b) + "): " + error +
          ". Nothing written.",
        vtkErrorCode::UserError);
      return false;
    }
    instances.push_back(std::move(instance));
  }
  if (!skipped.empty())
  {
    std::string names;
    for (const std::string& name : skipped)
    {
      names += (names.empty() ? "" : ", ") + name;
    }
    vtkWarningMacro(<< "Skipped " << skipped.size() << " failed tree"
                    << (skipped.size() == 1 ? "" : "s")
                    << " of the forest (no partition): " << names << ".");
  }
  if (instances.empty())
  {
    this->Fail("The forest has no tree to write (" + std::to_string(blocks) +
        " blocks, none with a tree). Nothing written.",
      vtkErrorCode::UserError);
    return false;
  }
  return true;
}

bool vtkTreeGLTFWriter::BuildSources(std::vector<ForestInstance>& instances,
  std::vector<std::unique_ptr<ExportState>>& sources,
  ModelFile& file)
{
  for (std::size_t i = 0; i < instances.size(); ++i)
  {
    ForestInstance& instance = instances[i];
    auto shared = std::find_if(sources.begin(),
      sources.end(),
      [&](const std::unique_ptr<ExportState>& s)
      {
        return instance.SourceId >= 0 && s->SourceId == instance.SourceId &&
          SameTree(s->Input, instance.Tree) &&
          (!this->ExportLeaves || SameTree(s->Leaves, instance.Leaves));
      });
    if (shared != sources.end())
    {
      instance.Source = static_cast<std::size_t>(shared - sources.begin());
      continue;
    }
    auto state = std::make_unique<ExportState>(file);
    state->SourceId = instance.SourceId;
    state->Block = static_cast<int>(instance.Block);
    state->BlockName = instance.Name;
    this->FailPrefix = "Tree " + instance.Name + ": ";
    if (!this->ReadSkeleton(*state, instance.Tree))
    {
      return false;
    }
    this->BuildBark(*state);
    if (!this->BuildLeaves(*state, instance.Leaves))
    {
      return false;
    }
    state->RestLocal = treeremodel::JointLocalTransforms(state->Bones, state->Merge, {});
    instance.Source = sources.size();
    sources.push_back(std::move(state));
    this->UpdateProgress(0.3 * static_cast<double>(i + 1) / instances.size());
  }
  this->FailPrefix.clear();
  return true;
}

bool vtkTreeGLTFWriter::SampleForestClips(std::vector<ForestInstance>& instances,
  std::vector<std::unique_ptr<ExportState>>& sources)
{
  if (this->AnimationDuration <= 0.0)
  {
    return true;
  }
  const double steps =
    std::max(1.0, std::round(this->AnimationDuration * this->FramesPerSecond)) + 1.0;
  double joints = 0.0;
  for (const ForestInstance& instance : instances)
  {
    joints += static_cast<double>(sources[instance.Source]->NumberOfJoints());
  }
  if (steps * joints > 1e8)
  {
    this->Fail("A clip of " + std::to_string(static_cast<long long>(steps)) + " keyframes x " +
        std::to_string(static_cast<long long>(joints)) +
        " joints of the forest's instances is too large (at most 1e8): shorten it, lower the "
        "keyframe rate or the joints. Nothing written.",
      vtkErrorCode::UserError);
    return false;
  }
  const auto n = static_cast<double>(instances.size());
  for (std::size_t i = 0; i < instances.size(); ++i)
  {
    this->ClipProgress[0] = 0.3 + 0.5 * static_cast<double>(i) / n;
    this->ClipProgress[1] = 0.5 / n;
    this->FailPrefix = "Tree " + instances[i].Name + ": ";
    if (!this->SampleWindClip(*sources[instances[i].Source], instances[i].Tree, instances[i].Clip))
    {
      return false;
    }
  }
  this->ClipProgress[0] = 0.3;
  this->ClipProgress[1] = 0.5;
  this->FailPrefix.clear();
  return true;
}

void vtkTreeGLTFWriter::AddForestModel(std::vector<ForestInstance>& instances,
  std::vector<std::unique_ptr<ExportState>>& sources,
  ModelFile& file)
{
  tinygltf::Model& model = file.Model;
  for (const auto& source : sources)
  {
    tinygltf::Mesh mesh;
    mesh.name = SourceName(source->Input, source->BlockName);
    mesh.primitives.push_back(AddPrimitive(file.Buffer, source->Bark, source->NumberOfJoints()));
    if (source->HasLeaves())
    {
      mesh.primitives.push_back(
        AddPrimitive(file.Buffer, source->LeafCards, source->NumberOfJoints()));
    }
    model.meshes.push_back(mesh);
  }
  std::vector<int> inverseBind(sources.size(), -1); // one set per source
  tinygltf::Animation animation;
  animation.name = "Wind";
  int times = -1;
  tinygltf::Scene scene;
  scene.name = "Forest";
  for (const ForestInstance& instance : instances)
  {
    const ExportState& source = *sources[instance.Source];
    SkeletonNodes names;
    names.Mesh = instance.Name + " mesh";
    names.Root = instance.Name;
    names.Skin = instance.Name + " skin";
    names.MeshIndex = static_cast<int>(instance.Source);
    names.Matrix = instance.Matrix;
    const int firstJoint = AddSkeleton(model,
      file.Buffer,
      source.Bones,
      source.Merge,
      source.RestLocal,
      names,
      inverseBind[instance.Source]);
    scene.nodes.push_back(firstJoint - 2); // the mesh node, untransformed, at the root
    scene.nodes.push_back(firstJoint - 1); // the placed skeleton
    if (!instance.Clip.Frames.empty())
    {
      AddWindChannels(animation,
        file.Buffer,
        times,
        instance.Clip.Times,
        instance.Clip.Frames,
        source.RestLocal,
        1e-6 * BoundsDiagonal(instance.Tree),
        firstJoint);
    }
  }
  if (!animation.channels.empty())
  {
    model.animations.push_back(animation);
  }
  file.Buffer.Finish();
  model.scenes.push_back(scene);
  model.defaultScene = 0;
}

void vtkTreeGLTFWriter::WriteForest(vtkPartitionedDataSetCollection* forest,
  const std::string& file)
{
  std::vector<ForestInstance> instances;
  ModelFile out;
  std::vector<std::unique_ptr<ExportState>> sources;
  if (!this->CollectInstances(forest, instances) || !this->BuildSources(instances, sources, out) ||
    !this->SampleForestClips(instances, sources))
  {
    return;
  }
  out.Model.asset.version = "2.0";
  out.Model.asset.generator = "TreeRemodel vtkTreeGLTFWriter";
  // The materials of the single tree: bark 0 (one normal map), leaves 1 if any tree has them.
  const auto leafy = std::find_if(sources.begin(),
    sources.end(),
    [](const std::unique_ptr<ExportState>& s) { return s->HasLeaves(); });
  if (!this->AddBarkMaterial(*sources[0]) ||
    (leafy != sources.end() && !this->AddLeafMaterial(**leafy)))
  {
    return;
  }
  this->AddForestModel(instances, sources, out);
  this->NumberOfMeshes = static_cast<int>(sources.size());
  this->NumberOfInstances = static_cast<int>(instances.size());
  this->NumberOfVertices = this->NumberOfTriangles = 0;
  this->NumberOfLeafVertices = this->NumberOfLeafTriangles = 0;
  this->NumberOfJoints = this->NumberOfMergedBranches = 0;
  for (const auto& source : sources)
  {
    this->NumberOfVertices += static_cast<vtkIdType>(source->Bark.VertexCount());
    this->NumberOfTriangles += static_cast<vtkIdType>(source->Bark.Indices.size() / 3);
    this->NumberOfLeafVertices += static_cast<vtkIdType>(source->LeafCards.VertexCount());
    this->NumberOfLeafTriangles += static_cast<vtkIdType>(source->LeafCards.Indices.size() / 3);
    this->NumberOfMergedBranches += source->Merge.MergedBranches;
    this->MeshSourcePointIds.push_back(source->SourcePointIds);
    this->MeshBlocks.push_back(source->Block);
  }
  for (const ForestInstance& instance : instances)
  {
    this->NumberOfJoints += static_cast<int>(sources[instance.Source]->NumberOfJoints());
  }
  this->SourcePointIds = sources[0]->SourcePointIds;
  this->LeafSourcePointIds = sources[0]->LeafSourcePointIds;
  this->UpdateProgress(0.9);
  this->WriteModel(out, file);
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
  os << indent << "ExportLeaves: " << this->ExportLeaves << "\n";
  os << indent << "LeafTexture: " << static_cast<void*>(this->LeafTexture) << "\n";
  os << indent << "LeafColor: " << this->LeafColor[0] << ", " << this->LeafColor[1] << ", "
     << this->LeafColor[2] << "\n";
  os << indent << "BakeNormalMap: " << this->BakeNormalMap << "\n";
  os << indent << "DisplacementMap: " << static_cast<void*>(this->DisplacementMap) << "\n";
  os << indent << "DisplacementScale: " << this->DisplacementScale << "\n";
}
