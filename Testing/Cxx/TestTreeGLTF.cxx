// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeGLTFWriter: the exported file read back with tinygltf and skinned on the CPU from
// its own joints, inverse bind matrices, weights and animation, against vtkSkinDeformer;
// the joint merge and its reported cost; refusals; VTK's own glTF importer.
#include "vtkActor.h"
#include "vtkActorCollection.h"
#include "vtkCellArray.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkGLTFImporter.h"
#include "vtkMapper.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSkinDeformer.h"
#include "vtkTreeGLTFWriter.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkWindAnimator.h"
#include "vtkXfrogReader.h"

#include "TestUtilities.h"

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
#include <cmath>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <map>
#include <string>
#include <vector>

namespace
{
const std::string Sample = std::string(TREEREMODEL_TEST_DATA) + "/sample-tree.obj";

std::string Temp(const std::string& name)
{
  return std::string(TREEREMODEL_TEST_TEMP) + "/" + name;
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

/// The sample tree, remodelled.
struct SampleTree
{
  vtkNew<vtkXfrogReader> Reader;
  vtkNew<vtkTreeRemodeler> Remodeler;
  double Diagonal = 0.0;
  SampleTree()
  {
    this->Reader->SetFileName(Sample.c_str());
    this->Remodeler->SetInputConnection(this->Reader->GetOutputPort());
    this->Remodeler->Update();
    this->Diagonal = this->Mesh()->GetLength();
  }
  vtkPolyData* Mesh() { return this->Remodeler->GetOutput(); }
};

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
std::vector<glm::dvec3> SkinFromFile(const tinygltf::Model& m, double time)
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
  const tinygltf::Primitive& prim = m.meshes.at(0).primitives.at(0);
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
}
