// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeGLTFWriter: the exported file read back with tinygltf and skinned on the CPU from
// its own joints, inverse bind matrices, weights and animation, against vtkSkinDeformer;
// the joint merge and its reported cost; refusals; VTK's own glTF importer.
#include "vtkActor.h"
#include "vtkActorCollection.h"
#include "vtkCellArray.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkGLTFImporter.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkMapper.h"
#include "vtkNew.h"
#include "vtkPNGReader.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSkinDeformer.h"
#include "vtkTreeForestReader.h"
#include "vtkTreeGLTFWriter.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkWindAnimator.h"
#include "vtkXfrogReader.h"

#include "SkinExport.h"
#include "TestUtilities.h"
#include "TreeGenerator.h"

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <tiny_gltf.h>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <glm/gtc/type_ptr.hpp>
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <string>
#include <vector>

namespace
{
const std::string Sample = std::string(TREEREMODEL_TEST_DATA) + "/sample-tree.obj";

std::string Temp(const std::string& name)
{
  return treeremodel::TemporaryPath(name);
}

bool Exists(const std::string& path)
{
  FILE* f = std::fopen(path.c_str(), "rb");
  if (f)
  {
    std::fclose(f);
  }
  return f != nullptr;
}

/// The sample tree, remodelled, with its leaves hung on the bones (port 2).
struct SampleTree
{
  vtkNew<vtkXfrogReader> Reader;
  vtkNew<vtkTreeRemodeler> Remodeler;
  double Diagonal = 0.0;
  SampleTree()
  {
    this->Reader->SetFileName(Sample.c_str());
    this->Remodeler->SetInputConnection(this->Reader->GetOutputPort());
    this->Remodeler->SetLeavesConnection(this->Reader->GetOutputPort(1));
    this->Remodeler->Update();
    this->Diagonal = this->Mesh()->GetLength();
  }
  vtkPolyData* Mesh() { return this->Remodeler->GetOutput(); }
  vtkPolyData* Leaves() { return this->Remodeler->GetLeavesOutput(); }
};

/// tinygltf's image callback, decoding PNG with VTK (tinygltf is built without stb):
/// rows from the top, as glTF stores them.
bool DecodePNG(tinygltf::Image* image,
  const int,
  std::string* err,
  std::string*,
  int,
  int,
  const unsigned char* bytes,
  int size,
  void*)
{
  vtkNew<vtkPNGReader> png;
  png->SetMemoryBuffer(bytes);
  png->SetMemoryBufferLength(static_cast<vtkIdType>(size));
  png->Update();
  vtkImageData* decoded = png->GetOutput();
  int dims[3];
  decoded->GetDimensions(dims);
  if (dims[0] < 1 || dims[1] < 1 || decoded->GetScalarType() != VTK_UNSIGNED_CHAR)
  {
    *err += "not an 8-bit PNG";
    return false;
  }
  const int components = decoded->GetNumberOfScalarComponents();
  image->width = dims[0];
  image->height = dims[1];
  image->component = components;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  const auto row = static_cast<std::size_t>(dims[0] * components);
  image->image.resize(row * static_cast<std::size_t>(dims[1]));
  const auto* texels = static_cast<const unsigned char*>(decoded->GetScalarPointer());
  for (int j = 0; j < dims[1]; ++j) // VTK's row 0 is the PNG's last
  {
    std::memcpy(&image->image[row * static_cast<std::size_t>(j)],
      texels + row * static_cast<std::size_t>(dims[1] - 1 - j),
      row);
  }
  return true;
}

/// Element `i` of an accessor as doubles (float, unsigned byte / short / int).
std::vector<double> Element(const tinygltf::Model& m, int accessor, std::size_t i)
{
  const tinygltf::Accessor& a = m.accessors[static_cast<std::size_t>(accessor)];
  const tinygltf::BufferView& v = m.bufferViews[static_cast<std::size_t>(a.bufferView)];
  const int n = tinygltf::GetNumComponentsInType(static_cast<uint32_t>(a.type));
  const int size = tinygltf::GetComponentSizeInBytes(static_cast<uint32_t>(a.componentType));
  const std::size_t stride = v.byteStride ? v.byteStride : static_cast<std::size_t>(n * size);
  const unsigned char* p = m.buffers[static_cast<std::size_t>(v.buffer)].data.data() +
    v.byteOffset + a.byteOffset + i * stride;
  std::vector<double> out(static_cast<std::size_t>(n));
  for (int c = 0; c < n; ++c)
  {
    const unsigned char* q = p + c * size;
    switch (a.componentType)
    {
      case TINYGLTF_COMPONENT_TYPE_FLOAT:
      {
        float f;
        std::memcpy(&f, q, 4);
        out[static_cast<std::size_t>(c)] = f;
        break;
      }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
        out[static_cast<std::size_t>(c)] = *q;
        break;
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      {
        std::uint16_t s;
        std::memcpy(&s, q, 2);
        out[static_cast<std::size_t>(c)] = s;
        break;
      }
      default:
      {
        std::uint32_t u;
        std::memcpy(&u, q, 4);
        out[static_cast<std::size_t>(c)] = u;
      }
    }
  }
  return out;
}

/// A glTF viewer's CPU skinning of the file's first skinned primitive at `time` (< 0: the
/// nodes' own transforms, no animation): joint world matrices from the node hierarchy and
/// the animation's LINEAR samplers, times the inverse bind matrices, blended by
/// JOINTS_0/WEIGHTS_0.
std::vector<glm::dvec3> SkinFromFile(const tinygltf::Model& m,
  double time,
  std::size_t primitive = 0)
{
  const std::size_t numNodes = m.nodes.size();
  std::vector<glm::dvec3> t(numNodes, glm::dvec3(0.0));
  std::vector<glm::dquat> r(numNodes, glm::dquat(1.0, 0.0, 0.0, 0.0));
  std::vector<int> parent(numNodes, -1);
  for (std::size_t n = 0; n < numNodes; ++n)
  {
    const tinygltf::Node& node = m.nodes[n];
    if (node.translation.size() == 3)
    {
      t[n] = glm::dvec3(node.translation[0], node.translation[1], node.translation[2]);
    }
    if (node.rotation.size() == 4)
    {
      r[n] = glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    }
    EXPECT_TRUE(node.matrix.empty() && node.scale.empty());
    for (int c : node.children)
    {
      parent[static_cast<std::size_t>(c)] = static_cast<int>(n);
    }
  }
  if (time >= 0.0 && !m.animations.empty())
  {
    for (const tinygltf::AnimationChannel& c : m.animations[0].channels)
    {
      const tinygltf::AnimationSampler& s =
        m.animations[0].samplers[static_cast<std::size_t>(c.sampler)];
      EXPECT_EQ(s.interpolation, "LINEAR");
      const std::size_t count = m.accessors[static_cast<std::size_t>(s.input)].count;
      std::size_t k = 0;
      while (k + 2 < count && Element(m, s.input, k + 1)[0] <= time)
      {
        ++k;
      }
      const double t0 = Element(m, s.input, k)[0], t1 = Element(m, s.input, k + 1)[0];
      const double a = std::clamp((time - t0) / (t1 - t0), 0.0, 1.0);
      const std::vector<double> v0 = Element(m, s.output, k), v1 = Element(m, s.output, k + 1);
      const auto node = static_cast<std::size_t>(c.target_node);
      if (c.target_path == "rotation")
      {
        r[node] = glm::slerp(
          glm::dquat(v0[3], v0[0], v0[1], v0[2]), glm::dquat(v1[3], v1[0], v1[1], v1[2]), a);
      }
      else if (c.target_path == "translation")
      {
        t[node] = glm::mix(glm::dvec3(v0[0], v0[1], v0[2]), glm::dvec3(v1[0], v1[1], v1[2]), a);
      }
    }
  }
  auto world = [&](std::size_t n)
  {
    glm::dmat4 w(1.0);
    for (int k = static_cast<int>(n); k >= 0; k = parent[static_cast<std::size_t>(k)])
    {
      glm::dmat4 local = glm::mat4_cast(r[static_cast<std::size_t>(k)]);
      local[3] = glm::dvec4(t[static_cast<std::size_t>(k)], 1.0);
      w = local * w;
    }
    return w;
  };
  const tinygltf::Skin& skin = m.skins.at(0);
  std::vector<glm::dmat4> jointMatrix(skin.joints.size());
  for (std::size_t j = 0; j < skin.joints.size(); ++j)
  {
    const std::vector<double> ibm = Element(m, skin.inverseBindMatrices, j);
    jointMatrix[j] = world(static_cast<std::size_t>(skin.joints[j])) * glm::make_mat4(ibm.data());
  }
  const tinygltf::Primitive& prim = m.meshes.at(0).primitives.at(primitive);
  const int pos = prim.attributes.at("POSITION");
  const int joints = prim.attributes.at("JOINTS_0");
  const int weights = prim.attributes.at("WEIGHTS_0");
  std::vector<glm::dvec3> out(m.accessors[static_cast<std::size_t>(pos)].count);
  for (std::size_t v = 0; v < out.size(); ++v)
  {
    const std::vector<double> p = Element(m, pos, v);
    const std::vector<double> j = Element(m, joints, v);
    const std::vector<double> w = Element(m, weights, v);
    glm::dmat4 blend(0.0);
    for (int k = 0; k < 4; ++k)
    {
      blend += w[static_cast<std::size_t>(k)] *
        jointMatrix[static_cast<std::size_t>(j[static_cast<std::size_t>(k)])];
    }
    out[v] = glm::dvec3(blend * glm::dvec4(p[0], p[1], p[2], 1.0));
  }
  return out;
}

tinygltf::Model Load(const std::string& file)
{
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(DecodePNG, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const bool ok = loader.LoadBinaryFromFile(&model, &err, &warn, file);
  EXPECT_TRUE(ok) << err;
  EXPECT_TRUE(warn.empty()) << warn;
  return model;
}

/// The base mesh posed by vtkWindAnimator + vtkSkinDeformer at `time`.
vtkSmartPointer<vtkPolyData> Posed(vtkPolyData* rest, double wind, double time)
{
  vtkNew<vtkWindAnimator> animator;
  animator->SetInputData(rest);
  animator->SetWindStrength(wind);
  vtkNew<vtkSkinDeformer> deformer;
  deformer->SetInputConnection(animator->GetOutputPort());
  deformer->UpdateTimeStep(time);
  return deformer->GetOutput();
}

/// Largest distance between the file's skinning and `reference` at the source points.
double MaxError(const std::vector<glm::dvec3>& file,
  const std::vector<vtkIdType>& source,
  vtkPolyData* reference)
{
  double worst = 0.0;
  for (std::size_t v = 0; v < file.size(); ++v)
  {
    double p[3];
    reference->GetPoint(source[v], p);
    worst = std::max(worst, glm::distance(file[v], glm::dvec3(p[0], p[1], p[2])));
  }
  return worst;
}
} // namespace

TEST(TreeGLTF, RoundTripMatchesSkinDeformerAtSeveralTimes)
{
  SampleTree tree;
  vtkPolyData* rest = tree.Mesh();
  const std::string file = Temp("gltf-roundtrip.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(rest);
  writer->SetFileName(file.c_str());
  writer->SetAnimationDuration(2.0);
  writer->SetFramesPerSecond(12.0);
  writer->GetWindAnimator()->SetWindStrength(1.5);
  ASSERT_EQ(writer->Write(), 1);
  ASSERT_EQ(writer->GetErrorCode(), 0u);
  EXPECT_EQ(writer->GetNumberOfKeyframes(), 25);
  const tinygltf::Model m = Load(file);

  // One joint per bone, parented as the bones are, resting at the bone's start.
  vtkFieldData* fd = rest->GetFieldData();
  vtkDataArray* start = fd->GetArray("BoneStart");
  vtkDataArray* boneParent = fd->GetArray("BoneParent");
  const vtkIdType bones = start->GetNumberOfTuples();
  ASSERT_EQ(m.skins.size(), 1u);
  const tinygltf::Skin& skin = m.skins[0];
  ASSERT_EQ(static_cast<vtkIdType>(skin.joints.size()), bones);
  std::vector<int> nodeParent(m.nodes.size(), -1), jointOfNode(m.nodes.size(), -1);
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
  {
    for (int c : m.nodes[n].children)
    {
      nodeParent[static_cast<std::size_t>(c)] = static_cast<int>(n);
    }
  }
  for (std::size_t j = 0; j < skin.joints.size(); ++j)
  {
    jointOfNode[static_cast<std::size_t>(skin.joints[j])] = static_cast<int>(j);
  }
  for (vtkIdType b = 0; b < bones; ++b)
  {
    const int node = skin.joints[static_cast<std::size_t>(b)];
    const int parentJoint = nodeParent[static_cast<std::size_t>(node)] < 0
      ? -1
      : jointOfNode[static_cast<std::size_t>(nodeParent[static_cast<std::size_t>(node)])];
    ASSERT_EQ(parentJoint, static_cast<int>(boneParent->GetComponent(b, 0))) << "bone " << b;
    const std::vector<double> ibm =
      Element(m, skin.inverseBindMatrices, static_cast<std::size_t>(b));
    double s[3];
    start->GetTuple(b, s);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_FLOAT_EQ(
        static_cast<float>(ibm[static_cast<std::size_t>(12 + k)]), static_cast<float>(-s[k]));
    }
  }

  // Weights: four, normalised, decreasing, joint 0 where unused; unit normals.
  const tinygltf::Primitive& prim = m.meshes.at(0).primitives.at(0);
  const std::size_t numVertices =
    m.accessors[static_cast<std::size_t>(prim.attributes.at("POSITION"))].count;
  ASSERT_EQ(writer->GetSourcePointIds().size(), numVertices);
  EXPECT_GE(static_cast<vtkIdType>(numVertices), rest->GetNumberOfPoints());
  for (std::size_t v = 0; v < numVertices; ++v)
  {
    const std::vector<double> j = Element(m, prim.attributes.at("JOINTS_0"), v);
    const std::vector<double> w = Element(m, prim.attributes.at("WEIGHTS_0"), v);
    EXPECT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0, 1e-6);
    for (int k = 0; k < 4; ++k)
    {
      if (k > 0)
      {
        EXPECT_LE(w[static_cast<std::size_t>(k)], w[static_cast<std::size_t>(k - 1)]);
      }
      if (w[static_cast<std::size_t>(k)] == 0.0)
      {
        EXPECT_EQ(j[static_cast<std::size_t>(k)], 0.0);
      }
    }
    const std::vector<double> n = Element(m, prim.attributes.at("NORMAL"), v);
    EXPECT_NEAR(std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]), 1.0, 1e-6);
  }
  // Bark v in world units: the wrapper's arc / root width times the branch's root width;
  // u as the input's, or one turn more at the seam.
  {
    std::map<int, double> rootWidth;
    vtkDataArray* boneBranch = fd->GetArray("BoneBranch");
    vtkDataArray* boneRootWidth = fd->GetArray("BoneBranchRootWidth");
    for (vtkIdType b = 0; b < bones; ++b)
    {
      rootWidth[static_cast<int>(boneBranch->GetComponent(b, 0))] =
        boneRootWidth->GetComponent(b, 0);
    }
    vtkDataArray* tcoords = rest->GetPointData()->GetTCoords();
    vtkDataArray* pointBranch = rest->GetPointData()->GetArray("BranchId");
    ASSERT_NE(tcoords, nullptr);
    ASSERT_NE(pointBranch, nullptr);
    int shifted = 0;
    for (std::size_t v = 0; v < numVertices; ++v)
    {
      const vtkIdType p = writer->GetSourcePointIds()[v];
      const std::vector<double> t = Element(m, prim.attributes.at("TEXCOORD_0"), v);
      const double width = rootWidth.at(static_cast<int>(pointBranch->GetComponent(p, 0)));
      EXPECT_NEAR(t[1], tcoords->GetComponent(p, 1) * width, 1e-5 * (1.0 + std::fabs(t[1])));
      const double du = t[0] - tcoords->GetComponent(p, 0);
      EXPECT_TRUE(std::fabs(du) < 1e-6 || std::fabs(du - 1.0) < 1e-6) << "vertex " << v;
      shifted += std::fabs(du - 1.0) < 1e-6 ? 1 : 0;
    }
    // Every duplicate is a copy one turn on; some points are used shifted only.
    EXPECT_GT(shifted, 0);
    EXPECT_LE(static_cast<vtkIdType>(numVertices) - rest->GetNumberOfPoints(), shifted);
  }
  // No triangle spans the u seam: u was unwrapped per face, as the mapper does.
  const int uv = prim.attributes.at("TEXCOORD_0");
  for (std::size_t i = 0; i + 2 < m.accessors[static_cast<std::size_t>(prim.indices)].count; i += 3)
  {
    double lo = 1e9, hi = -1e9;
    for (std::size_t k = 0; k < 3; ++k)
    {
      const auto v = static_cast<std::size_t>(Element(m, prim.indices, i + k)[0]);
      const double u = Element(m, uv, v)[0];
      lo = std::min(lo, u);
      hi = std::max(hi, u);
    }
    ASSERT_LE(hi - lo, 0.5) << "triangle " << i / 3;
  }

  // The rest pose is the base mesh; each keyframe is vtkSkinDeformer's posed mesh.
  const double tolerance = 1e-5 * tree.Diagonal;
  EXPECT_LT(MaxError(SkinFromFile(m, -1.0), writer->GetSourcePointIds(), rest), tolerance);
  for (double time : { 0.0, 0.5, 1.25, 2.0 })
  {
    vtkSmartPointer<vtkPolyData> posed = Posed(rest, 1.5, time);
    const std::vector<glm::dvec3> skinned = SkinFromFile(m, time);
    const double error = MaxError(skinned, writer->GetSourcePointIds(), posed);
    std::cout << "t = " << time << ": file vs vtkSkinDeformer " << error / tree.Diagonal
              << " of the tree size\n";
    EXPECT_LT(error, tolerance) << "t = " << time;
    // Controls: the wind moves the tree well beyond the tolerance, and another time's pose
    // does not match.
    EXPECT_GT(MaxError(skinned, writer->GetSourcePointIds(), rest), 1e-3 * tree.Diagonal);
    vtkSmartPointer<vtkPolyData> other = Posed(rest, 1.5, time + 0.25);
    EXPECT_GT(MaxError(skinned, writer->GetSourcePointIds(), other), 100 * tolerance);
  }
}

TEST(TreeGLTF, RefinedExportSkinsAsTheRefinementPoses)
{
  // The close-up mesh the GPU draws, refined on the CPU with its skin (SkinnedOutput), then
  // exported: the file's skinning must match the refined mesh's skin, and stay close to
  // vtkTreeRefinement's own posed refinement.
  SampleTree tree;
  vtkPolyData* rest = tree.Mesh();
  double centre[3];
  rest->GetCenter(centre);
  vtkNew<vtkTreeRefinement> refine;
  refine->SetInputData(rest);
  refine->SetCameraPosition(centre);
  refine->SetMaxTessellationLevel(16);
  refine->SkinnedOutputOn();
  refine->Update();
  vtkPolyData* refined = refine->GetOutput();
  ASSERT_GT(refined->GetNumberOfPolys(), 2 * rest->GetNumberOfPolys());
  const std::string file = Temp("gltf-refined.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(refined);
  writer->SetFileName(file.c_str());
  writer->SetAnimationDuration(1.0);
  writer->SetFramesPerSecond(4.0);
  ASSERT_EQ(writer->Write(), 1);
  EXPECT_EQ(writer->GetNumberOfTriangles(), refined->GetNumberOfPolys());
  const tinygltf::Model m = Load(file);
  const double tolerance = 1e-5 * tree.Diagonal;
  EXPECT_LT(MaxError(SkinFromFile(m, -1.0), writer->GetSourcePointIds(), refined), tolerance);
  for (double time : { 0.25, 1.0 })
  {
    vtkNew<vtkWindAnimator> animator;
    animator->SetInputData(rest);
    vtkNew<vtkTreeRefinement> posed;
    posed->SetInputConnection(animator->GetOutputPort());
    posed->SetCameraPosition(centre);
    posed->SetMaxTessellationLevel(16);
    posed->UpdateTimeStep(time);
    ASSERT_EQ(posed->GetOutput()->GetNumberOfPoints(), refined->GetNumberOfPoints());
    const std::vector<glm::dvec3> skinned = SkinFromFile(m, time);
    // Exact against the refined mesh's own four weights posed by vtkSkinDeformer ...
    const double exact = MaxError(skinned, writer->GetSourcePointIds(), Posed(refined, 1.0, time));
    EXPECT_LT(exact, tolerance) << "t = " << time;
    // ... and close to the GPU's skinning, which blends all (up to 12) bones of the face:
    // keeping the strongest four costs a little.
    const double error = MaxError(skinned, writer->GetSourcePointIds(), posed->GetOutput());
    std::cout << "refined, t = " << time << ": file vs vtkSkinDeformer " << exact / tree.Diagonal
              << ", vs vtkTreeRefinement (all face bones) " << error / tree.Diagonal
              << " of the tree size\n";
    EXPECT_LT(error, 1e-3 * tree.Diagonal) << "t = " << time;
    EXPECT_GT(MaxError(skinned, writer->GetSourcePointIds(), refined), 1e-3 * tree.Diagonal);
  }
}

TEST(TreeGLTF, MaxJointsMergesSmallBranchesAndReportsTheDisplacement)
{
  SampleTree tree;
  vtkPolyData* rest = tree.Mesh();
  const std::string file = Temp("gltf-merged.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(rest);
  writer->SetFileName(file.c_str());
  writer->SetMaxJoints(64);
  writer->SetAnimationDuration(1.0);
  writer->SetFramesPerSecond(8.0);
  ASSERT_EQ(writer->Write(), 1);
  EXPECT_LE(writer->GetNumberOfJoints(), 64);
  EXPECT_GT(writer->GetNumberOfJoints(), 8);
  EXPECT_GT(writer->GetNumberOfMergedBranches(), 0);
  EXPECT_EQ(writer->GetMergeDisplacementRest(), 0.0);
  EXPECT_GT(writer->GetMergeDisplacementClip(), 1e-4 * tree.Diagonal);
  const tinygltf::Model m = Load(file);
  ASSERT_EQ(static_cast<int>(m.skins.at(0).joints.size()), writer->GetNumberOfJoints());
  // The reported displacement is what the file costs against every bone's skinning.
  const double tolerance = 1e-5 * tree.Diagonal;
  EXPECT_LT(MaxError(SkinFromFile(m, -1.0), writer->GetSourcePointIds(), rest), tolerance);
  double worst = 0.0;
  for (int f = 0; f <= 8; ++f)
  {
    vtkSmartPointer<vtkPolyData> posed = Posed(rest, 1.0, f / 8.0);
    worst = std::max(worst, MaxError(SkinFromFile(m, f / 8.0), writer->GetSourcePointIds(), posed));
  }
  std::cout << writer->GetNumberOfJoints() << " joints, " << writer->GetNumberOfMergedBranches()
            << " branches merged: file vs vtkSkinDeformer " << worst / tree.Diagonal
            << ", reported " << writer->GetMergeDisplacementClip() / tree.Diagonal
            << " of the tree size\n";
  EXPECT_NEAR(worst, writer->GetMergeDisplacementClip(), tolerance);

  // Fewer joints than the trunk's bones: impossible, refused, nothing written.
  const std::string impossible = Temp("gltf-impossible.glb");
  std::remove(impossible.c_str());
  vtkNew<vtkTreeGLTFWriter> tiny;
  tiny->SetInputData(rest);
  tiny->SetFileName(impossible.c_str());
  tiny->SetMaxJoints(1);
  vtkNew<treeremodel::MessageCollector> messages;
  tiny->AddObserver(vtkCommand::ErrorEvent, messages);
  tiny->Write();
  EXPECT_NE(tiny->GetErrorCode(), 0u);
  EXPECT_NE(messages->Errors.find("at most 1 joints"), std::string::npos) << messages->Errors;
  EXPECT_FALSE(Exists(impossible));
}

TEST(TreeGLTF, LoopedClipEndsWhereItStarts)
{
  SampleTree tree;
  const std::string file = Temp("gltf-loop.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(tree.Mesh());
  writer->SetFileName(file.c_str());
  writer->SetAnimationDuration(1.5);
  writer->SetFramesPerSecond(10.0);
  writer->LoopAnimationOn();
  ASSERT_EQ(writer->Write(), 1);
  const tinygltf::Model m = Load(file);
  const std::vector<glm::dvec3> first = SkinFromFile(m, 0.0), last = SkinFromFile(m, 1.5);
  const std::vector<glm::dvec3> middle = SkinFromFile(m, 0.7);
  double ends = 0.0, moved = 0.0;
  for (std::size_t v = 0; v < first.size(); ++v)
  {
    ends = std::max(ends, glm::distance(first[v], last[v]));
    moved = std::max(moved, glm::distance(first[v], middle[v]));
  }
  EXPECT_LT(ends, 1e-5 * tree.Diagonal);
  EXPECT_GT(moved, 1e-3 * tree.Diagonal);
}

TEST(TreeGLTF, RefusesAPlainMeshAnUnwritablePathAndAHugeClip)
{
  // A plain triangle: no bones, refused with a clear message, nothing written.
  vtkNew<vtkPolyData> plain;
  vtkNew<vtkPoints> points;
  points->InsertNextPoint(0, 0, 0);
  points->InsertNextPoint(1, 0, 0);
  points->InsertNextPoint(0, 1, 0);
  plain->SetPoints(points);
  vtkNew<vtkCellArray> polys;
  const vtkIdType ids[3] = { 0, 1, 2 };
  polys->InsertNextCell(3, ids);
  plain->SetPolys(polys);
  const std::string file = Temp("gltf-plain.glb");
  std::remove(file.c_str());
  vtkNew<vtkTreeGLTFWriter> writer;
  vtkNew<treeremodel::MessageCollector> messages;
  writer->AddObserver(vtkCommand::ErrorEvent, messages);
  writer->SetInputData(plain);
  writer->SetFileName(file.c_str());
  writer->Write();
  EXPECT_NE(writer->GetErrorCode(), 0u);
  EXPECT_NE(messages->Errors.find("not a remodelled tree"), std::string::npos) << messages->Errors;
  EXPECT_FALSE(Exists(file));

  SampleTree tree;
  vtkNew<vtkTreeGLTFWriter> nowhere;
  vtkNew<treeremodel::MessageCollector> more;
  nowhere->AddObserver(vtkCommand::ErrorEvent, more);
  nowhere->SetInputData(tree.Mesh());
  nowhere->SetFileName(Temp("no-such-folder/tree.glb").c_str());
  nowhere->Write();
  EXPECT_NE(nowhere->GetErrorCode(), 0u);
  EXPECT_NE(more->Errors.find("no-such-folder/tree.glb"), std::string::npos) << more->Errors;

  // A saved tree with a bone id past the bone table: refused by the input check.
  vtkNew<vtkPolyData> corrupt;
  corrupt->DeepCopy(tree.Mesh());
  corrupt->GetPointData()->GetArray("BoneIds")->SetComponent(7, 0, 99999);
  const std::string bad = Temp("gltf-corrupt.glb");
  std::remove(bad.c_str());
  vtkNew<vtkTreeGLTFWriter> checked;
  vtkNew<treeremodel::MessageCollector> invalid;
  checked->AddObserver(vtkCommand::ErrorEvent, invalid);
  checked->SetInputData(corrupt);
  checked->SetFileName(bad.c_str());
  checked->Write();
  EXPECT_NE(checked->GetErrorCode(), 0u);
  EXPECT_NE(invalid->Errors.find("BoneIds"), std::string::npos) << invalid->Errors;
  EXPECT_FALSE(Exists(bad));

  // A clip too large to hold (an hour at 1000 keyframes/s) is refused before any work.
  const std::string huge = Temp("gltf-huge-clip.glb");
  std::remove(huge.c_str());
  vtkNew<vtkTreeGLTFWriter> hour;
  vtkNew<treeremodel::MessageCollector> clip;
  hour->AddObserver(vtkCommand::ErrorEvent, clip);
  hour->SetInputData(tree.Mesh());
  hour->SetFileName(huge.c_str());
  hour->SetAnimationDuration(3600.0);
  hour->SetFramesPerSecond(1000.0);
  hour->Write();
  EXPECT_NE(hour->GetErrorCode(), 0u);
  EXPECT_NE(clip->Errors.find("too large"), std::string::npos) << clip->Errors;
  EXPECT_FALSE(Exists(huge));
}

TEST(TreeGLTF, VTKImporterReadsTheSameTriangles)
{
  SampleTree tree;
  const std::string file = Temp("gltf-importer.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(tree.Mesh());
  writer->SetFileName(file.c_str());
  ASSERT_EQ(writer->Write(), 1);
  vtkNew<vtkGLTFImporter> importer;
  importer->SetFileName(file.c_str());
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  importer->SetRenderWindow(window);
  importer->Update();
  vtkIdType triangles = 0;
  vtkActorCollection* actors = importer->GetRenderer()->GetActors();
  actors->InitTraversal();
  while (vtkActor* actor = actors->GetNextActor())
  {
    auto* data = vtkPolyData::SafeDownCast(actor->GetMapper()->GetInput());
    ASSERT_NE(data, nullptr);
    triangles += data->GetNumberOfPolys();
  }
  EXPECT_EQ(triangles, writer->GetNumberOfTriangles());
  EXPECT_EQ(triangles, tree.Mesh()->GetNumberOfPolys());

  // With the leaves and the baked normal map (an image in the buffer): the bark's and the
  // leaves' triangles, in two actors.
  const std::string leafy = Temp("gltf-importer-leaves.glb");
  writer->SetLeavesData(tree.Leaves());
  writer->BakeNormalMapOn();
  writer->SetFileName(leafy.c_str());
  ASSERT_EQ(writer->Write(), 1);
  ASSERT_GT(writer->GetNumberOfLeafTriangles(), 0);
  vtkNew<vtkGLTFImporter> again;
  again->SetFileName(leafy.c_str());
  vtkNew<vtkRenderWindow> other;
  other->SetOffScreenRendering(1);
  again->SetRenderWindow(other);
  again->Update();
  vtkIdType both = 0;
  int numActors = 0;
  vtkActorCollection* all = again->GetRenderer()->GetActors();
  all->InitTraversal();
  while (vtkActor* actor = all->GetNextActor())
  {
    auto* data = vtkPolyData::SafeDownCast(actor->GetMapper()->GetInput());
    ASSERT_NE(data, nullptr);
    both += data->GetNumberOfPolys();
    ++numActors;
  }
  EXPECT_EQ(numActors, 2);
  EXPECT_EQ(both, writer->GetNumberOfTriangles() + writer->GetNumberOfLeafTriangles());
}

TEST(TreeGLTF, LeavesAreASecondPrimitiveThatRidesTheirBones)
{
  // The leaves on port 1 become primitive 1 on the bark's skin; the file's own skinning of
  // them at several times is the leaves posed on the CPU (vtkWindAnimator +
  // vtkSkinDeformer on vtkLeafAttacher's output), as the CLI and the viewer pose them
  // without the per-leaf flutter.
  SampleTree tree;
  vtkPolyData* rest = tree.Mesh();
  vtkPolyData* leaves = tree.Leaves();
  ASSERT_GT(leaves->GetNumberOfCells(), 0);
  const std::string file = Temp("gltf-leaves.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(rest);
  writer->SetLeavesData(leaves);
  writer->SetFileName(file.c_str());
  writer->SetAnimationDuration(2.0);
  writer->SetFramesPerSecond(12.0);
  writer->GetWindAnimator()->SetWindStrength(1.5);
  ASSERT_EQ(writer->Write(), 1);
  ASSERT_EQ(writer->GetErrorCode(), 0u);
  const tinygltf::Model m = Load(file);
  ASSERT_EQ(m.meshes.size(), 1u);
  ASSERT_EQ(m.meshes[0].primitives.size(), 2u);
  ASSERT_EQ(m.skins.size(), 1u);
  const tinygltf::Primitive& prim = m.meshes[0].primitives[1];
  // Fanned polygons: one triangle per corner beyond two.
  vtkIdType expectedTriangles = 0;
  {
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    vtkCellArray* polys = leaves->GetPolys();
    for (polys->InitTraversal(); polys->GetNextCell(npts, pts);)
    {
      expectedTriangles += npts >= 3 ? npts - 2 : 0;
    }
  }
  EXPECT_EQ(writer->GetNumberOfLeafTriangles(), expectedTriangles);
  EXPECT_EQ(m.accessors[static_cast<std::size_t>(prim.indices)].count,
    static_cast<std::size_t>(3 * expectedTriangles));
  const std::size_t numVertices =
    m.accessors[static_cast<std::size_t>(prim.attributes.at("POSITION"))].count;
  ASSERT_EQ(writer->GetLeafSourcePointIds().size(), numVertices);
  EXPECT_EQ(static_cast<vtkIdType>(numVertices), writer->GetNumberOfLeafVertices());
  // Its own double-sided, leaf-coloured material, not the bark's.
  ASSERT_GE(prim.material, 0);
  const tinygltf::Material& material = m.materials[static_cast<std::size_t>(prim.material)];
  EXPECT_NE(prim.material, m.meshes[0].primitives[0].material);
  EXPECT_TRUE(material.doubleSided);
  EXPECT_GT(material.pbrMetallicRoughness.baseColorFactor[1],
    material.pbrMetallicRoughness.baseColorFactor[0]); // green
  // Weights as the leaves' (rigid or a 0.5 / 0.5 joint blend), normalised; unit normals
  // equal to the leaves' own; the leaves' texture coordinates.
  vtkDataArray* normals = leaves->GetPointData()->GetNormals()
    ? leaves->GetPointData()->GetNormals()
    : leaves->GetPointData()->GetArray("Normals");
  vtkDataArray* uv = leaves->GetPointData()->GetTCoords();
  ASSERT_NE(normals, nullptr);
  ASSERT_NE(uv, nullptr);
  for (std::size_t v = 0; v < numVertices; ++v)
  {
    const vtkIdType p = writer->GetLeafSourcePointIds()[v];
    const std::vector<double> w = Element(m, prim.attributes.at("WEIGHTS_0"), v);
    EXPECT_NEAR(w[0] + w[1] + w[2] + w[3], 1.0, 1e-6);
    const std::vector<double> n = Element(m, prim.attributes.at("NORMAL"), v);
    double ref[3];
    normals->GetTuple(p, ref);
    const double len = std::sqrt(ref[0] * ref[0] + ref[1] * ref[1] + ref[2] * ref[2]);
    for (int k = 0; k < 3; ++k)
    {
      EXPECT_NEAR(n[static_cast<std::size_t>(k)], ref[k] / len, 1e-6);
    }
    const std::vector<double> t = Element(m, prim.attributes.at("TEXCOORD_0"), v);
    EXPECT_NEAR(t[0], uv->GetComponent(p, 0), 1e-6);
    EXPECT_NEAR(t[1], uv->GetComponent(p, 1), 1e-6);
  }

  const double tolerance = 1e-5 * tree.Diagonal;
  EXPECT_LT(MaxError(SkinFromFile(m, -1.0, 1), writer->GetLeafSourcePointIds(), leaves), tolerance);
  for (double time : { 0.0, 0.5, 1.25, 2.0 })
  {
    vtkSmartPointer<vtkPolyData> posed = Posed(leaves, 1.5, time);
    const std::vector<glm::dvec3> skinned = SkinFromFile(m, time, 1);
    const double error = MaxError(skinned, writer->GetLeafSourcePointIds(), posed);
    std::cout << "leaves, t = " << time << ": file vs CPU-posed leaves " << error / tree.Diagonal
              << " of the tree size\n";
    EXPECT_LT(error, tolerance) << "t = " << time;
    // Controls: the leaves move, and another time's pose does not match.
    EXPECT_GT(MaxError(skinned, writer->GetLeafSourcePointIds(), leaves), 1e-3 * tree.Diagonal);
    EXPECT_GT(MaxError(skinned, writer->GetLeafSourcePointIds(), Posed(leaves, 1.5, time + 0.25)),
      100 * tolerance);
  }

  // ExportLeaves off: the bark alone.
  const std::string bare = Temp("gltf-no-leaves.glb");
  writer->SetFileName(bare.c_str());
  writer->ExportLeavesOff();
  ASSERT_EQ(writer->Write(), 1);
  EXPECT_EQ(Load(bare).meshes.at(0).primitives.size(), 1u);
  EXPECT_EQ(writer->GetNumberOfLeafTriangles(), 0);
}

TEST(TreeGLTF, MergedJointsCarryTheLeavesWithinTheReportedCost)
{
  // With MaxJoints the leaves are re-weighted through the same merge: every joint index is
  // in range, and the file's leaves stay within the reported clip displacement of the
  // leaves posed with every bone.
  SampleTree tree;
  const std::string file = Temp("gltf-leaves-merged.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(tree.Mesh());
  writer->SetLeavesData(tree.Leaves());
  writer->SetFileName(file.c_str());
  writer->SetMaxJoints(40);
  writer->SetAnimationDuration(1.0);
  writer->SetFramesPerSecond(8.0);
  ASSERT_EQ(writer->Write(), 1);
  ASSERT_EQ(writer->GetNumberOfJoints(), 40);
  const double cost = writer->GetMergeDisplacementClip();
  EXPECT_GT(cost, 0.0);
  const tinygltf::Model m = Load(file);
  const tinygltf::Primitive& prim = m.meshes.at(0).primitives.at(1);
  const std::size_t numVertices =
    m.accessors[static_cast<std::size_t>(prim.attributes.at("POSITION"))].count;
  for (std::size_t v = 0; v < numVertices; ++v)
  {
    for (double j : Element(m, prim.attributes.at("JOINTS_0"), v))
    {
      EXPECT_LT(j, 40.0);
    }
  }
  double worst = 0.0;
  for (double time : { 0.25, 0.5, 1.0 }) // keyframes: the cost is measured there
  {
    worst = std::max(worst,
      MaxError(SkinFromFile(m, time, 1),
        writer->GetLeafSourcePointIds(),
        Posed(tree.Leaves(), 1.0, time)));
  }
  std::cout << "merged to 40 joints: leaves off by " << worst << ", reported " << cost << "\n";
  EXPECT_LE(worst, cost + 1e-5 * tree.Diagonal);
  EXPECT_GT(worst, 1e-5 * tree.Diagonal); // the merge does move leaves
}

TEST(TreeGLTF, LeafTextureIsAlphaMaskedAndKeepsItsOrientation)
{
  SampleTree tree;
  // 4 x 2 RGBA: VTK's row 0 (t = 0, the stalk) red and opaque, row 1 blue, half clear.
  vtkNew<vtkImageData> image;
  image->SetDimensions(4, 2, 1);
  image->AllocateScalars(VTK_UNSIGNED_CHAR, 4);
  auto* texels = static_cast<unsigned char*>(image->GetScalarPointer());
  for (int i = 0; i < 4; ++i)
  {
    const unsigned char bottom[4] = { 200, 0, 0, 255 };
    const unsigned char top[4] = { 0, 0, 200, static_cast<unsigned char>(i < 2 ? 0 : 255) };
    std::memcpy(texels + 4 * i, bottom, 4);
    std::memcpy(texels + 16 + 4 * i, top, 4);
  }
  const std::string file = Temp("gltf-leaf-texture.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(tree.Mesh());
  writer->SetLeavesData(tree.Leaves());
  writer->SetLeafTexture(image);
  writer->SetFileName(file.c_str());
  ASSERT_EQ(writer->Write(), 1);
  const tinygltf::Model m = Load(file);
  const tinygltf::Material& leaf =
    m.materials.at(static_cast<std::size_t>(m.meshes.at(0).primitives.at(1).material));
  EXPECT_EQ(leaf.alphaMode, "MASK");
  EXPECT_DOUBLE_EQ(leaf.alphaCutoff, 0.5);
  EXPECT_TRUE(leaf.doubleSided);
  const int t = leaf.pbrMetallicRoughness.baseColorTexture.index;
  ASSERT_GE(t, 0);
  const tinygltf::Texture& texture = m.textures.at(static_cast<std::size_t>(t));
  EXPECT_EQ(m.samplers.at(static_cast<std::size_t>(texture.sampler)).wrapT,
    TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE);
  const tinygltf::Image& png = m.images.at(static_cast<std::size_t>(texture.source));
  EXPECT_EQ(png.mimeType, "image/png");
  ASSERT_EQ(png.width, 4);
  ASSERT_EQ(png.height, 2);
  ASSERT_EQ(png.component, 4);
  // glTF's first row is v = 0: the stalk's red row, as VTK draws it at t = 0.
  EXPECT_EQ(png.image[0], 200);
  EXPECT_EQ(png.image[3], 255);
  EXPECT_EQ(png.image[16 + 2], 200);
  EXPECT_EQ(png.image[16 + 3], 0);
  // The bark keeps its own untextured material.
  EXPECT_LT(m.materials.at(0).pbrMetallicRoughness.baseColorTexture.index, 0);
}

TEST(TreeGLTF, BakedNormalMapIsTheDisplacementMapsAndAddressedByTheMappersUV)
{
  SampleTree tree;
  vtkPolyData* rest = tree.Mesh();
  const std::string file = Temp("gltf-normal-map.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(rest);
  writer->SetFileName(file.c_str());
  writer->BakeNormalMapOn();
  ASSERT_EQ(writer->Write(), 1);
  const tinygltf::Model m = Load(file);
  const tinygltf::Material& bark = m.materials.at(0);
  ASSERT_GE(bark.normalTexture.index, 0);
  EXPECT_EQ(bark.normalTexture.texCoord, 1);
  const tinygltf::Texture& texture =
    m.textures.at(static_cast<std::size_t>(bark.normalTexture.index));
  const tinygltf::Image& image = m.images.at(static_cast<std::size_t>(texture.source));
  EXPECT_EQ(image.mimeType, "image/png");
  ASSERT_EQ(image.width, 256);
  ASSERT_EQ(image.height, 256);
  ASSERT_EQ(image.component, 3);
  // Texel for texel the built-in bark map's (the mapper's default) baked normals, row 0
  // first; each a unit normal facing out, to 8-bit rounding.
  treeremodel::refine::DisplacementMap builtIn;
  builtIn.Width = builtIn.Height = 256;
  builtIn.Values = treeremodel::refine::BuildBarkMap(256);
  const std::vector<std::uint8_t> expected = treeremodel::EncodeNormalMap(
    treeremodel::BakeNormalMap(builtIn, writer->GetDisplacementScale()));
  ASSERT_EQ(image.image.size(), expected.size());
  EXPECT_TRUE(std::equal(expected.begin(), expected.end(), image.image.begin()));
  int tilted = 0;
  for (std::size_t k = 0; k + 2 < image.image.size(); k += 3)
  {
    const glm::dvec3 n(image.image[k] / 127.5 - 1.0,
      image.image[k + 1] / 127.5 - 1.0,
      image.image[k + 2] / 127.5 - 1.0);
    ASSERT_NEAR(glm::length(n), 1.0, 0.01) << "texel " << k / 3;
    ASSERT_GT(n.z, 0.0);
    tilted += std::fabs(n.x) > 0.02 ? 1 : 0;
  }
  EXPECT_GT(tilted, 256 * 256 / 10);
  // TEXCOORD_1: the mesh's own u, v (one turn more at the seam), where the mapper samples.
  const tinygltf::Primitive& prim = m.meshes.at(0).primitives.at(0);
  ASSERT_TRUE(prim.attributes.count("TEXCOORD_1"));
  vtkDataArray* tcoords = rest->GetPointData()->GetTCoords();
  for (std::size_t v = 0; v < writer->GetSourcePointIds().size(); v += 5)
  {
    const vtkIdType p = writer->GetSourcePointIds()[v];
    const std::vector<double> t = Element(m, prim.attributes.at("TEXCOORD_1"), v);
    const double du = t[0] - tcoords->GetComponent(p, 0);
    EXPECT_TRUE(std::fabs(du) < 1e-6 || std::fabs(du - 1.0) < 1e-6) << "vertex " << v;
    EXPECT_NEAR(t[1], tcoords->GetComponent(p, 1), 1e-6);
  }

  // TANGENT: unit, orthogonal to the normal, w = +-1, along dP/du of TEXCOORD_1 and with
  // cross(N, T) w along dP/dv, at (nearly) every corner of every triangle.
  ASSERT_TRUE(prim.attributes.count("TANGENT"));
  const int tangents = prim.attributes.at("TANGENT");
  const int positions = prim.attributes.at("POSITION");
  const int normals = prim.attributes.at("NORMAL");
  const int uv1 = prim.attributes.at("TEXCOORD_1");
  for (std::size_t v = 0; v < writer->GetSourcePointIds().size(); ++v)
  {
    const std::vector<double> t = Element(m, tangents, v);
    const std::vector<double> n = Element(m, normals, v);
    const glm::dvec3 tangent(t[0], t[1], t[2]), normal(n[0], n[1], n[2]);
    ASSERT_NEAR(glm::length(tangent), 1.0, 1e-6) << "vertex " << v;
    ASSERT_NEAR(glm::dot(tangent, normal), 0.0, 1e-5) << "vertex " << v;
    ASSERT_EQ(std::fabs(t[3]), 1.0) << "vertex " << v;
  }
  double corners = 0.0, alongU = 0.0, alongV = 0.0; // weighted by the triangles' areas
  for (std::size_t i = 0; i + 2 < m.accessors[static_cast<std::size_t>(prim.indices)].count; i += 3)
  {
    std::size_t v[3];
    glm::dvec3 p[3];
    glm::dvec2 st[3];
    for (std::size_t k = 0; k < 3; ++k)
    {
      v[k] = static_cast<std::size_t>(Element(m, prim.indices, i + k)[0]);
      const std::vector<double> q = Element(m, positions, v[k]);
      const std::vector<double> w = Element(m, uv1, v[k]);
      p[k] = glm::dvec3(q[0], q[1], q[2]);
      st[k] = glm::dvec2(w[0], w[1]);
    }
    const glm::dvec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
    const glm::dvec2 s1 = st[1] - st[0], s2 = st[2] - st[0];
    const double det = s1.x * s2.y - s2.x * s1.y;
    if (std::fabs(det) < 1e-12)
    {
      continue;
    }
    const glm::dvec3 pu = (e1 * s2.y - e2 * s1.y) / det, pv = (e2 * s1.x - e1 * s2.x) / det;
    for (std::size_t k = 0; k < 3; ++k)
    {
      const std::vector<double> t = Element(m, tangents, v[k]);
      const std::vector<double> n = Element(m, normals, v[k]);
      const glm::dvec3 tangent(t[0], t[1], t[2]), normal(n[0], n[1], n[2]);
      const double area = glm::length(glm::cross(e1, e2));
      corners += area;
      alongU += glm::dot(tangent, pu) > 0.0 ? area : 0.0;
      alongV += glm::dot(glm::cross(normal, tangent) * t[3], pv) > 0.0 ? area : 0.0;
    }
  }
  std::cout << "tangent along dP/du on " << alongU / corners << ", bitangent along dP/dv on "
            << alongV / corners << " of the bark's area\n";
  EXPECT_GT(alongU, 0.97 * corners);
  EXPECT_GT(alongV, 0.97 * corners);

  // A flat displacement map: every texel (0.5, 0.5, 1).
  vtkNew<vtkImageData> flat;
  flat->SetDimensions(16, 8, 1);
  flat->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  std::memset(flat->GetScalarPointer(), 90, 16 * 8);
  const std::string flatFile = Temp("gltf-normal-map-flat.glb");
  writer->SetFileName(flatFile.c_str());
  writer->SetDisplacementMap(flat);
  ASSERT_EQ(writer->Write(), 1);
  const tinygltf::Model f = Load(flatFile);
  const tinygltf::Image& flatImage = f.images.at(0);
  ASSERT_EQ(flatImage.width, 16);
  ASSERT_EQ(flatImage.height, 8);
  for (std::size_t k = 0; k + 2 < flatImage.image.size(); k += 3)
  {
    ASSERT_EQ(flatImage.image[k], 128);
    ASSERT_EQ(flatImage.image[k + 1], 128);
    ASSERT_EQ(flatImage.image[k + 2], 255);
  }
  // Off (the default): no image, no TEXCOORD_1.
  vtkNew<vtkTreeGLTFWriter> plain;
  plain->SetInputData(rest);
  const std::string plainFile = Temp("gltf-no-normal-map.glb");
  plain->SetFileName(plainFile.c_str());
  ASSERT_EQ(plain->Write(), 1);
  const tinygltf::Model p = Load(plainFile);
  EXPECT_TRUE(p.images.empty());
  EXPECT_FALSE(p.meshes.at(0).primitives.at(0).attributes.count("TEXCOORD_1"));
  EXPECT_FALSE(p.meshes.at(0).primitives.at(0).attributes.count("TANGENT"));
}

TEST(TreeGLTF, RefusesLeavesWithoutBonesOrOnAnotherSkeleton)
{
  SampleTree tree;
  // Leaves stripped of their weights (a hand-made .vtp): refused, nothing written.
  vtkNew<vtkPolyData> bare;
  bare->DeepCopy(tree.Leaves());
  bare->GetPointData()->RemoveArray("BoneIds");
  const std::string file = Temp("gltf-bad-leaves.glb");
  std::remove(file.c_str());
  vtkNew<vtkTreeGLTFWriter> writer;
  vtkNew<treeremodel::MessageCollector> messages;
  writer->AddObserver(vtkCommand::ErrorEvent, messages);
  writer->SetInputData(tree.Mesh());
  writer->SetLeavesData(bare);
  writer->SetFileName(file.c_str());
  writer->Write();
  EXPECT_NE(writer->GetErrorCode(), 0u);
  EXPECT_NE(messages->Errors.find("leaves are not hung on the bones"), std::string::npos)
    << messages->Errors;
  EXPECT_FALSE(Exists(file));
  // Leaves of another tree (a bone moved): refused.
  vtkNew<vtkPolyData> other;
  other->DeepCopy(tree.Leaves());
  vtkDataArray* start = other->GetFieldData()->GetArray("BoneStart");
  start->SetComponent(3, 0, start->GetComponent(3, 0) + 0.5);
  vtkNew<vtkTreeGLTFWriter> mismatched;
  vtkNew<treeremodel::MessageCollector> more;
  mismatched->AddObserver(vtkCommand::ErrorEvent, more);
  mismatched->SetInputData(tree.Mesh());
  mismatched->SetLeavesData(other);
  mismatched->SetFileName(file.c_str());
  mismatched->Write();
  EXPECT_NE(mismatched->GetErrorCode(), 0u);
  EXPECT_NE(more->Errors.find("another skeleton"), std::string::npos) << more->Errors;
  EXPECT_FALSE(Exists(file));
}

// Forests (issue 18): a vtkTreeRemodeler collection in one scene, one mesh per source tree
// shared by its instances, each instance with its own skin and placed skeleton.
namespace
{
/// `folder`/`stem`.obj: a small generated tree (seed `seed`) with leaves.
void SmallTree(const std::string& folder, const std::string& stem, unsigned seed)
{
  treeremodel::TreeGeneratorOptions options;
  options.Seed = seed;
  options.Levels = 2;
  options.ChildrenPerBranch = { 4 };
  options.SectionsPerBranch = 4;
  options.Leaves = true;
  std::string error;
  ASSERT_TRUE(treeremodel::WriteXfrogObjFile(
    treeremodel::GenerateTree(options), options, folder + "/" + stem + ".obj", error))
    << error;
}

/// A placement table in a fresh folder (`rows` after the header), read and remodelled.
struct Forest
{
  vtkNew<vtkTreeForestReader> Reader;
  vtkNew<vtkTreeRemodeler> Remodeler;
  std::string Folder;
  Forest(const std::string& name, const std::string& rows)
  {
    this->Folder = Temp("gltf-forest-" + name);
    std::filesystem::remove_all(this->Folder);
    std::filesystem::create_directories(this->Folder);
    SmallTree(this->Folder, "oak", 3);
    SmallTree(this->Folder, "ash", 7);
    std::ofstream(this->Folder + "/stand.csv") << "file,x,y,z,rotation,scale\n" << rows;
    this->Reader->SetFileName((this->Folder + "/stand.csv").c_str());
    this->Remodeler->SetInputConnection(this->Reader->GetOutputPort(0));
    this->Remodeler->SetLeavesConnection(this->Reader->GetOutputPort(1));
    treeremodel::UpdateQuietly(this->Remodeler); // a missing file is a warning
  }
  vtkPartitionedDataSetCollection* Trees() { return this->Remodeler->GetForestOutput(0); }
  vtkPartitionedDataSetCollection* Leaves() { return this->Remodeler->GetForestOutput(2); }
  vtkPolyData* Tree(unsigned int block)
  {
    vtkPartitionedDataSet* p = this->Trees()->GetPartitionedDataSet(block);
    return p && p->GetNumberOfPartitions() > 0 ? vtkPolyData::SafeDownCast(p->GetPartition(0))
                                               : nullptr;
  }
  std::string Name(unsigned int block)
  {
    return this->Trees()->GetMetaData(block)->Get(vtkCompositeDataSet::NAME());
  }
};

/// The row-major TreePlacement of `tree` as a matrix.
glm::dmat4 Placement(vtkPolyData* tree)
{
  double m[16];
  tree->GetFieldData()->GetArray("TreePlacement")->GetTuple(0, m);
  return glm::transpose(glm::make_mat4(m)); // make_mat4 reads column-major
}

/// A glTF viewer's world positions of primitive `primitive` of the mesh on node `meshNode`,
/// skinned by that node's skin at `time` (< 0: no animation): nodes' matrices or TRS, the
/// first animation's LINEAR channels, joint world matrices times inverse bind matrices.
std::vector<glm::dvec3> SkinInstance(const tinygltf::Model& m,
  int meshNode,
  double time,
  std::size_t primitive = 0)
{
  const std::size_t numNodes = m.nodes.size();
  std::vector<glm::dvec3> t(numNodes, glm::dvec3(0.0));
  std::vector<glm::dquat> r(numNodes, glm::dquat(1.0, 0.0, 0.0, 0.0));
  std::vector<int> parent(numNodes, -1);
  for (std::size_t n = 0; n < numNodes; ++n)
  {
    const tinygltf::Node& node = m.nodes[n];
    if (node.translation.size() == 3)
    {
      t[n] = glm::make_vec3(node.translation.data());
    }
    if (node.rotation.size() == 4)
    {
      r[n] = glm::dquat(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]);
    }
    EXPECT_TRUE(node.scale.empty());
    for (int c : node.children)
    {
      parent[static_cast<std::size_t>(c)] = static_cast<int>(n);
    }
  }
  for (const tinygltf::AnimationChannel& c : time >= 0.0 && !m.animations.empty()
      ? m.animations[0].channels
      : std::vector<tinygltf::AnimationChannel>())
  {
    const tinygltf::AnimationSampler& s =
      m.animations[0].samplers[static_cast<std::size_t>(c.sampler)];
    const std::size_t count = m.accessors[static_cast<std::size_t>(s.input)].count;
    std::size_t k = 0;
    while (k + 2 < count && Element(m, s.input, k + 1)[0] <= time)
    {
      ++k;
    }
    const double t0 = Element(m, s.input, k)[0], t1 = Element(m, s.input, k + 1)[0];
    const double a = std::clamp((time - t0) / (t1 - t0), 0.0, 1.0);
    const std::vector<double> v0 = Element(m, s.output, k), v1 = Element(m, s.output, k + 1);
    const auto node = static_cast<std::size_t>(c.target_node);
    EXPECT_TRUE(m.nodes[node].matrix.empty()); // an animated node has no matrix
    if (c.target_path == "rotation")
    {
      r[node] = glm::slerp(
        glm::dquat(v0[3], v0[0], v0[1], v0[2]), glm::dquat(v1[3], v1[0], v1[1], v1[2]), a);
    }
    else
    {
      t[node] = glm::mix(glm::make_vec3(v0.data()), glm::make_vec3(v1.data()), a);
    }
  }
  auto world = [&](int n)
  {
    glm::dmat4 w(1.0);
    for (int k = n; k >= 0; k = parent[static_cast<std::size_t>(k)])
    {
      const tinygltf::Node& node = m.nodes[static_cast<std::size_t>(k)];
      glm::dmat4 local = glm::mat4_cast(r[static_cast<std::size_t>(k)]);
      local[3] = glm::dvec4(t[static_cast<std::size_t>(k)], 1.0);
      w = (node.matrix.size() == 16 ? glm::make_mat4(node.matrix.data()) : local) * w;
    }
    return w;
  };
  const tinygltf::Node& node = m.nodes.at(static_cast<std::size_t>(meshNode));
  // A skinned mesh node's own transform is ignored: it must have none, at the scene root.
  EXPECT_TRUE(node.matrix.empty() && node.translation.empty() && node.rotation.empty());
  EXPECT_EQ(parent[static_cast<std::size_t>(meshNode)], -1);
  const tinygltf::Skin& skin = m.skins.at(static_cast<std::size_t>(node.skin));
  std::vector<glm::dmat4> jointMatrix(skin.joints.size());
  for (std::size_t j = 0; j < skin.joints.size(); ++j)
  {
    const std::vector<double> ibm = Element(m, skin.inverseBindMatrices, j);
    jointMatrix[j] = world(skin.joints[j]) * glm::make_mat4(ibm.data());
  }
  const tinygltf::Primitive& prim =
    m.meshes.at(static_cast<std::size_t>(node.mesh)).primitives.at(primitive);
  const int pos = prim.attributes.at("POSITION");
  std::vector<glm::dvec3> out(m.accessors[static_cast<std::size_t>(pos)].count);
  for (std::size_t v = 0; v < out.size(); ++v)
  {
    const std::vector<double> p = Element(m, pos, v);
    const std::vector<double> j = Element(m, prim.attributes.at("JOINTS_0"), v);
    const std::vector<double> w = Element(m, prim.attributes.at("WEIGHTS_0"), v);
    glm::dmat4 blend(0.0);
    for (std::size_t k = 0; k < 4; ++k)
    {
      blend += w[k] * jointMatrix[static_cast<std::size_t>(j[k])];
    }
    out[v] = glm::dvec3(blend * glm::dvec4(p[0], p[1], p[2], 1.0));
  }
  return out;
}

/// The node called `name`, or -1.
int NodeNamed(const tinygltf::Model& m, const std::string& name)
{
  for (std::size_t n = 0; n < m.nodes.size(); ++n)
  {
    if (m.nodes[n].name == name)
    {
      return static_cast<int>(n);
    }
  }
  return -1;
}

/// Writes `forest` (and its leaves) to `file`; its warnings into `warnings`.
bool WriteForest(vtkTreeGLTFWriter* writer,
  Forest& forest,
  const std::string& file,
  std::string* warnings = nullptr)
{
  vtkNew<treeremodel::MessageCollector> messages;
  writer->AddObserver(vtkCommand::WarningEvent, messages);
  writer->SetInputData(forest.Trees());
  writer->SetLeavesData(forest.Leaves());
  writer->SetFileName(file.c_str());
  const bool ok = writer->Write() == 1 && writer->GetErrorCode() == 0;
  if (warnings)
  {
    *warnings = messages->Warnings;
  }
  return ok;
}

const char* StandRows = "oak.obj,0,0,0,0,1\n"
                        "ash.obj,10,0,0,45,1.5\n"
                        "oak.obj,6,0,-3,90,2\n"
                        "gone.obj,3,0,3,0,1\n"
                        "oak.obj,-5,0,4,180,0.5\n"
                        "ash.obj,20,0,0,-30,1\n";
} // namespace

TEST(TreeGLTF, ForestSharesOneMeshPerSourceAndPlacesEachInstancesSkeleton)
{
  Forest forest("stand", StandRows);
  ASSERT_EQ(forest.Trees()->GetNumberOfPartitionedDataSets(), 6u);
  ASSERT_EQ(forest.Tree(3), nullptr); // gone.obj: a failed tree
  const std::string file = Temp("gltf-forest.glb");
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetAnimationDuration(1.0);
  writer->SetFramesPerSecond(8.0);
  writer->GetWindAnimator()->SetWindStrength(1.5);
  std::string warnings;
  ASSERT_TRUE(WriteForest(writer, forest, file, &warnings));
  // The failed block is skipped and named.
  EXPECT_NE(warnings.find("Skipped 1 failed tree"), std::string::npos) << warnings;
  EXPECT_NE(warnings.find(forest.Name(3)), std::string::npos) << warnings;
  const tinygltf::Model m = Load(file);
  // One mesh per source (bark and leaves), its attributes written once; a skin per instance.
  EXPECT_EQ(writer->GetNumberOfMeshes(), 2);
  EXPECT_EQ(writer->GetNumberOfInstances(), 5);
  ASSERT_EQ(m.meshes.size(), 2u);
  ASSERT_EQ(m.skins.size(), 5u);
  ASSERT_EQ(m.scenes.size(), 1u);
  EXPECT_EQ(m.scenes[0].nodes.size(), 10u);
  std::set<int> positions, inverseBinds;
  for (const tinygltf::Mesh& mesh : m.meshes)
  {
    ASSERT_EQ(mesh.primitives.size(), 2u);
    for (const tinygltf::Primitive& p : mesh.primitives)
    {
      positions.insert(p.attributes.at("POSITION"));
    }
  }
  for (const tinygltf::Skin& skin : m.skins)
  {
    inverseBinds.insert(skin.inverseBindMatrices);
  }
  EXPECT_EQ(positions.size(), 4u);
  EXPECT_EQ(inverseBinds.size(), 2u);
  ASSERT_EQ(m.animations.size(), 1u);

  std::set<int> joints;
  std::vector<std::vector<glm::dvec3>> posedOaks; // source frame, per oak instance
  for (unsigned int b = 0; b < 6; ++b)
  {
    vtkPolyData* tree = forest.Tree(b);
    if (!tree)
    {
      EXPECT_EQ(NodeNamed(m, forest.Name(b)), -1);
      continue;
    }
    SCOPED_TRACE(forest.Name(b));
    const glm::dmat4 placement = Placement(tree);
    // The skeleton's root, named after the block, holds the placement (column-major).
    const int root = NodeNamed(m, forest.Name(b));
    const int meshNode = NodeNamed(m, forest.Name(b) + " mesh");
    ASSERT_GE(root, 0);
    ASSERT_GE(meshNode, 0);
    const tinygltf::Node& rootNode = m.nodes[static_cast<std::size_t>(root)];
    if (b == 0)
    {
      EXPECT_TRUE(rootNode.matrix.empty()); // the identity is left out
    }
    else
    {
      ASSERT_EQ(rootNode.matrix.size(), 16u);
      const glm::dmat4 matrix = glm::make_mat4(rootNode.matrix.data());
      for (int c = 0; c < 4; ++c)
      {
        for (int r = 0; r < 4; ++r)
        {
          EXPECT_NEAR(matrix[c][r], placement[c][r], 1e-12);
        }
      }
    }
    const tinygltf::Node& node = m.nodes[static_cast<std::size_t>(meshNode)];
    const tinygltf::Skin& skin = m.skins.at(static_cast<std::size_t>(node.skin));
    EXPECT_EQ(skin.skeleton, root);
    for (int j : skin.joints)
    {
      EXPECT_TRUE(joints.insert(j).second) << "joint node " << j << " in two skins";
    }
    // Its mesh is its source's.
    const int block = writer->GetMeshBlock(node.mesh);
    ASSERT_GE(block, 0);
    EXPECT_EQ(forest.Tree(static_cast<unsigned>(block))->GetPoints(), tree->GetPoints());
    const std::vector<vtkIdType>& source = writer->GetSourcePointIds(node.mesh);
    // World positions through the nodes and the skin: the mesh placed by TreePlacement, at
    // rest and posed by vtkSkinDeformer (each instance its own gust phase).
    const double scale = glm::length(glm::dvec3(placement[0]));
    const double tolerance = 1e-5 * tree->GetLength() * scale;
    for (const double time : { -1.0, 0.0, 0.625, 1.0 }) // keyframes: no interpolation
    {
      vtkSmartPointer<vtkPolyData> posed =
        time < 0.0 ? vtkSmartPointer<vtkPolyData>(tree) : Posed(tree, 1.5, time);
      const std::vector<glm::dvec3> world = SkinInstance(m, meshNode, time);
      ASSERT_EQ(world.size(), source.size());
      double worst = 0.0;
      for (std::size_t v = 0; v < world.size(); ++v)
      {
        double p[3];
        posed->GetPoint(source[v], p);
        const glm::dvec3 expected(placement * glm::dvec4(p[0], p[1], p[2], 1.0));
        worst = std::max(worst, glm::distance(world[v], expected));
      }
      EXPECT_LT(worst, tolerance) << "t = " << time;
      if (time == 0.625 && block == 0) // an oak
      {
        std::vector<glm::dvec3> local(world.size());
        const glm::dmat4 inverse = glm::inverse(placement);
        for (std::size_t v = 0; v < world.size(); ++v)
        {
          local[v] = glm::dvec3(inverse * glm::dvec4(world[v], 1.0));
        }
        posedOaks.push_back(local);
      }
    }
  }
  EXPECT_EQ(joints.size(), static_cast<std::size_t>(writer->GetNumberOfJoints()));
  // The oaks stand at different places along the wind: their poses differ.
  ASSERT_EQ(posedOaks.size(), 3u);
  double apart = 0.0;
  for (std::size_t v = 0; v < posedOaks[0].size(); ++v)
  {
    apart = std::max(apart, glm::distance(posedOaks[0][v], posedOaks[1][v]));
  }
  EXPECT_GT(apart, 1e-4 * forest.Tree(0)->GetLength());
}

TEST(TreeGLTF, ForestFileGrowsWithSourcesNotInstances)
{
  // One oak, ten oaks, ten trees of two sources; still (a clip grows with the instances).
  std::string ten, mixed;
  for (int i = 0; i < 10; ++i)
  {
    ten += "oak.obj," + std::to_string(3 * i) + ",0,0," + std::to_string(36 * i) + ",1\n";
    mixed += std::string(i % 2 ? "ash" : "oak") + ".obj," + std::to_string(3 * i) + ",0,0,0,1\n";
  }
  Forest one("one", "oak.obj,0,0,0,0,1\n"), many("ten", ten), two("mixed", mixed);
  struct Written
  {
    std::uintmax_t Bytes = 0;
    std::size_t Buffer = 0, Meshes = 0, Skins = 0;
    int Joints = 0;
  };
  auto write = [](Forest& forest, const std::string& name)
  {
    const std::string file = Temp("gltf-forest-size-" + name + ".glb");
    vtkNew<vtkTreeGLTFWriter> writer;
    EXPECT_TRUE(WriteForest(writer, forest, file));
    const tinygltf::Model m = Load(file);
    return Written{ std::filesystem::file_size(file),
      m.buffers.at(0).data.size(),
      m.meshes.size(),
      m.skins.size(),
      writer->GetNumberOfJoints() };
  };
  const Written a = write(one, "1"), b = write(many, "10"), c = write(two, "2x5");
  std::cout << "forest file: 1 oak " << a.Bytes << " B, 10 oaks " << b.Bytes
            << " B, 5 oaks + 5 ashes " << c.Bytes << " B\n";
  EXPECT_EQ(a.Meshes, 1u);
  EXPECT_EQ(b.Meshes, 1u);
  EXPECT_EQ(c.Meshes, 2u);
  EXPECT_EQ(b.Skins, 10u);
  // The binary buffer is the source's alone: ten instances add no byte to it.
  EXPECT_EQ(a.Buffer, b.Buffer);
  // Each further instance costs its nodes' JSON alone: under 128 bytes a joint, and ten
  // instances take under a quarter of ten files of one tree.
  EXPECT_LT(static_cast<double>(b.Bytes - a.Bytes) / 9.0, 128.0 * a.Joints + 256.0)
    << a.Joints << " joints a tree";
  EXPECT_LT(b.Bytes, 10 * a.Bytes / 4);
  // A second source adds its own mesh: about one more tree's buffer.
  EXPECT_GT(c.Buffer, a.Buffer + a.Buffer / 2);
}

TEST(TreeGLTF, ForestRefusesBadPlacementsNoTreeAndOneTreesLeaves)
{
  Forest forest("bad", "oak.obj,0,0,0,0,1\nash.obj,4,0,0,0,1\n");
  const std::string file = Temp("gltf-forest-bad.glb");
  std::remove(file.c_str());
  auto refused = [&](vtkDataObject* trees, vtkDataObject* leaves, const std::string& message)
  {
    vtkNew<vtkTreeGLTFWriter> writer;
    vtkNew<treeremodel::MessageCollector> messages;
    writer->AddObserver(vtkCommand::ErrorEvent, messages);
    writer->AddObserver(vtkCommand::WarningEvent, messages);
    writer->SetInputData(trees);
    writer->SetLeavesData(leaves);
    writer->SetFileName(file.c_str());
    writer->Write();
    EXPECT_NE(writer->GetErrorCode(), 0u) << message;
    EXPECT_NE(messages->Errors.find(message), std::string::npos) << messages->Errors;
    EXPECT_FALSE(Exists(file));
  };
  // A sheared placement: no glTF node holds it.
  vtkNew<vtkPartitionedDataSetCollection> sheared;
  sheared->ShallowCopy(forest.Trees());
  vtkNew<vtkPolyData> ash;
  ash->ShallowCopy(forest.Tree(1));
  vtkNew<vtkFieldData> fd;
  fd->DeepCopy(forest.Tree(1)->GetFieldData());
  ash->SetFieldData(fd);
  vtkDataArray* placement = fd->GetArray("TreePlacement");
  placement->SetComponent(0, 1, 0.5);
  vtkNew<vtkPartitionedDataSet> block;
  block->SetPartition(0, ash);
  sheared->SetPartitionedDataSet(1, block);
  refused(
    sheared, nullptr, "Tree " + forest.Name(1) + " (block 1): TreePlacement is not a rotation");
  // A forest whose every tree failed.
  vtkNew<vtkPartitionedDataSetCollection> empty;
  empty->SetNumberOfPartitionedDataSets(2);
  refused(empty, nullptr, "The forest has no tree to write (2 blocks");
  // One tree's leaves beside a forest, and a forest's leaves beside one tree.
  refused(forest.Trees(), forest.Tree(0), "are one tree but the input is a forest");
  refused(forest.Tree(0), forest.Leaves(), "are a forest but the input is one tree");
  // A tree of the forest that is not remodelled: named.
  vtkNew<vtkPartitionedDataSetCollection> plain;
  plain->ShallowCopy(forest.Trees());
  vtkNew<vtkPolyData> bare;
  bare->DeepCopy(forest.Tree(0));
  bare->GetPointData()->RemoveArray("BoneIds");
  vtkNew<vtkPartitionedDataSet> bareBlock;
  bareBlock->SetPartition(0, bare);
  plain->SetPartitionedDataSet(0, bareBlock);
  refused(plain, nullptr, "Tree " + forest.Name(0) + ": The input is not a remodelled tree");
}

// docs/benchmarks.md: one forest file against one file per tree, the writer alone, one run.
// TREEREMODEL_GLTF_FOREST_N trees (default 100) of two sources; still, then a 1 s clip.
TEST(TreeGLTF, DISABLED_BenchForestAgainstSingleExports)
{
  const char* count = std::getenv("TREEREMODEL_GLTF_FOREST_N");
  const int n = count ? std::max(1, std::atoi(count)) : 100;
  std::string rows;
  for (int i = 0; i < n; ++i)
  {
    rows += std::string(i % 2 ? "ash" : "oak") + ".obj," + std::to_string(5 * (i % 10)) + ",0," +
      std::to_string(5 * (i / 10)) + "," + std::to_string(37 * i % 360) + "," +
      std::to_string(0.8 + 0.04 * (i % 10)) + "\n";
  }
  Forest forest("bench", rows);
  auto seconds = [](std::chrono::steady_clock::time_point since)
  { return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count(); };
  for (const double clip : { 0.0, 1.0 })
  {
    const std::string file = Temp("gltf-bench-forest.glb");
    vtkNew<vtkTreeGLTFWriter> writer;
    writer->SetAnimationDuration(clip);
    auto start = std::chrono::steady_clock::now();
    ASSERT_TRUE(WriteForest(writer, forest, file));
    const double forestTime = seconds(start);
    const auto forestBytes = std::filesystem::file_size(file);
    std::uintmax_t singleBytes = 0;
    start = std::chrono::steady_clock::now();
    for (unsigned int b = 0; b < forest.Trees()->GetNumberOfPartitionedDataSets(); ++b)
    {
      const std::string single = Temp("gltf-bench-single.glb");
      vtkNew<vtkTreeGLTFWriter> one;
      one->SetAnimationDuration(clip);
      one->SetInputData(forest.Tree(b));
      one->SetLeavesData(
        vtkPolyData::SafeDownCast(forest.Leaves()->GetPartitionedDataSet(b)->GetPartition(0)));
      one->SetFileName(single.c_str());
      ASSERT_EQ(one->Write(), 1);
      singleBytes += std::filesystem::file_size(single);
    }
    const double singleTime = seconds(start);
    std::cout << n << " trees, clip " << clip << " s: forest file " << forestBytes << " B in "
              << forestTime << " s; " << n << " single files " << singleBytes << " B in "
              << singleTime << " s; size " << static_cast<double>(singleBytes) / forestBytes
              << "x, time " << singleTime / forestTime << "x smaller/faster\n";
  }
}
