// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeForestMapper.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLBufferObject.h"
#include "vtkOpenGLHelper.h"
#include "vtkOpenGLIndexBufferObject.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkProperty.h"
#include "vtkRenderer.h"
#include "vtkShaderProgram.h"
#include "vtkSmartPointer.h"
#include "vtkTexture.h"
#include "vtkTextureObject.h"
#include "vtkTreeLeafMapper.h"
#include "vtkTreeTessellationMapper.h"
#include "vtk_glew.h"

#include "TreeArrayNames.h"
#include "TreeBufferTexture.h"
#include "TreeDataValidation.h"
#include "TreePolyDataState.h"
#include "TreeRunCulling.h"
#include "TreeTableLayout.h"
#include "TreeTablePacker.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace
{
namespace arrays = treeremodel::arrays;

// Field arrays that belong to one instance, not to the shared source geometry.
bool IsPerInstanceArray(const char* name)
{
  if (!name)
  {
    return false;
  }
  for (const char* n :
    { arrays::BonePose, arrays::ForestTreeId, arrays::TreePlacement, arrays::TreeSource })
  {
    if (std::string(name) == n)
    {
      return true;
    }
  }
  return false;
}
}

//------------------------------------------------------------------------------
// One instance of a source tree: where its polydata is in the forest and how it is placed.
struct ForestInstance
{
  vtkIdType Block = -1;
  unsigned int Partition = 0;
  vtkSmartPointer<vtkMatrix4x4> Placement; // model matrix in the forest
  vtkDataArray* Poses = nullptr;           // its BonePose, if any (owned by its polydata)
  int PoseBase = 0;                        // first bone of its poses in the pose table
  vtkIdType TreeId = -1;                   // its ForestTreeId, else its block
  vtkPolyData* Leaves = nullptr;           // its leaves, if any (owned by the leaves input)
};

// Draws every instance of one source tree: a vtkTreeTessellationMapper whose shaders
// take the TREE_INSTANCED path, with the instance and pose tables beside its own.
class vtkTreeForestHelper : public vtkTreeTessellationMapper
{
public:
  static vtkTreeForestHelper* New();
  vtkTypeMacro(vtkTreeForestHelper, vtkTreeTessellationMapper);

  std::vector<ForestInstance>* Instances = nullptr;
  long SingleInstance = -1; // >= 0: draw only this one (PerInstanceStatistics)
  std::vector<char> Chosen; // per instance: drawn by the last instanced draw
  vtkIdType InstancesDrawn = 0;
  vtkIdType PoseUploads = 0;
  vtkIdType PoseArrays = 0;

  void SetParametersFrom(const treeremodel::refine::Parameters& p)
  {
    this->Parameters = p;
    this->Modified();
  }

  /// Whether the next RenderPiece would tessellate (after checking the input).
  bool WillTessellate(vtkRenderer* ren, vtkActor* act)
  {
    vtkPolyData* input = this->GetInput();
    if (!input || !this->InputIsValid(input))
    {
      return false;
    }
    this->CurrentInput = input;
    return this->CanTessellate(ren, act);
  }

  /// The pose table of the last draw (null where no instance is posed) and the scale of
  /// its translations (the tables' ModelScale), for the leaves.
  vtkTextureObject* GetPoseTexture() const
  {
    return this->InstancePosed ? this->InstancePoseTexture.Get() : nullptr;
  }
  double GetPoseScale() const { return this->Tables ? this->Tables->ModelScale : 1.0; }

  void ReleaseGraphicsResources(vtkWindow* win) override
  {
    for (auto* texture : { &this->InstanceTexture, &this->InstancePoseTexture })
    {
      if (*texture)
      {
        (*texture)->ReleaseGraphicsResources(win);
        *texture = nullptr;
      }
    }
    for (auto* buffer : { &this->InstanceBuffer, &this->InstancePoseBuffer })
    {
      if (*buffer)
      {
        (*buffer)->ReleaseGraphicsResources();
        *buffer = nullptr;
      }
    }
    this->PoseState.clear();
    this->Superclass::ReleaseGraphicsResources(win);
  }

protected:
  vtkTreeForestHelper() = default;
  ~vtkTreeForestHelper() override = default;

  std::string GetShaderDefines() override
  {
    return "#define TREE_INSTANCED 1\n" + treeremodel::InstanceLayoutGLSLDefines();
  }

  // The batch is whole runs, those not culled for every instance; each class of
  // instances draws its own runs of it, instanced.
  void DrawPatchBatch(std::size_t first, std::size_t count, int) override
  {
    const std::vector<treeremodel::PatchRun>& runs = this->Tables->Runs;
    auto begin = std::lower_bound(runs.begin(),
      runs.end(),
      first,
      [](const treeremodel::PatchRun& run, std::size_t f) { return run.First < f; });
    const std::size_t r0 = static_cast<std::size_t>(begin - runs.begin());
    for (const CullClass& c : this->Classes)
    {
      std::size_t from = 0, patches = 0;
      auto flush = [&]()
      {
        if (patches > 0)
        {
          this->DrawProgram->SetUniformi("treePrimitiveBase", static_cast<int>(from));
          this->DrawProgram->SetUniformi("treeInstanceBase", static_cast<int>(c.First));
          glDrawElementsInstanced(GL_PATCHES,
            static_cast<GLsizei>(3 * patches),
            GL_UNSIGNED_INT,
            reinterpret_cast<const void*>(from * 3 * sizeof(GLuint)),
            static_cast<GLsizei>(c.Count));
        }
        patches = 0;
      };
      for (std::size_t r = r0; r < runs.size() && runs[r].First < first + count; ++r)
      {
        if (c.Culled[r])
        {
          flush();
          continue;
        }
        if (patches == 0)
        {
          from = runs[r].First;
        }
        patches += runs[r].Count;
      }
      flush();
    }
  }

  std::vector<char> CulledRuns(vtkRenderer*, vtkActor*) override { return this->RunsCulled; }

  void RenderPieceStart(vtkRenderer* ren, vtkActor* act) override
  {
    this->Superclass::RenderPieceStart(ren, act);
    this->InstancesDrawn = 0;
    this->Chosen.clear();
    this->InstancePosed = false;
    if (!this->Tessellating)
    {
      return;
    }
    auto* renWin = static_cast<vtkOpenGLRenderWindow*>(ren->GetRenderWindow());
    this->UpdateInstancePoses(renWin);
    this->ChooseInstances(ren, act);
    treeremodel::UploadBufferTexture(
      this->InstanceBuffer, this->InstanceTexture, renWin, this->InstanceTexels);
    this->InstanceTexture->Activate();
    if (this->InstancePosed)
    {
      this->InstancePoseTexture->Activate();
    }
    this->InstanceTexturesActive = true;
  }

  void RenderPieceFinish(vtkRenderer* ren, vtkActor* act) override
  {
    if (this->InstanceTexturesActive)
    {
      this->InstanceTexturesActive = false;
      this->InstanceTexture->Deactivate();
      if (this->InstancePosed)
      {
        this->InstancePoseTexture->Deactivate();
      }
    }
    this->Superclass::RenderPieceFinish(ren, act);
  }

  void SetMapperShaderParameters(vtkOpenGLHelper& cellBO, vtkRenderer* ren, vtkActor* act) override
  {
    this->Superclass::SetMapperShaderParameters(cellBO, ren, act);
    if (!this->Tessellating || !cellBO.Program || !this->InstanceTexture)
    {
      return;
    }
    vtkShaderProgram* program = cellBO.Program;
    this->DrawProgram = program;
    program->SetUniformi("treeInstances", this->InstanceTexture->GetTextureUnit());
    program->SetUniformi("treeInstanceBase", 0);
    if (this->InstancePosed)
    {
      program->SetUniformi("treeBonePoses", this->InstancePoseTexture->GetTextureUnit());
      program->SetUniformi("treePosed", 1);
    }
  }

private:
  vtkTreeForestHelper(const vtkTreeForestHelper&) = delete;
  void operator=(const vtkTreeForestHelper&) = delete;

  // The pose table: an identity block (for instances without poses) and then each
  // distinct valid pose array once; uploaded when any of them changes.
  void UpdateInstancePoses(vtkOpenGLRenderWindow* renWin)
  {
    const int bones = this->Tables->NumberOfBones;
    std::vector<std::uintptr_t> state;
    std::vector<vtkDataArray*> distinct;
    for (ForestInstance& instance : *this->Instances)
    {
      if (instance.Poses &&
        std::find(distinct.begin(), distinct.end(), instance.Poses) == distinct.end())
      {
        distinct.push_back(instance.Poses);
        state.push_back(reinterpret_cast<std::uintptr_t>(instance.Poses));
        state.push_back(static_cast<std::uintptr_t>(instance.Poses->GetMTime()));
      }
    }
    state.push_back(static_cast<std::uintptr_t>(bones));
    if (distinct.empty() || bones <= 0)
    {
      for (ForestInstance& instance : *this->Instances)
      {
        instance.PoseBase = 0;
      }
      this->PoseState.clear();
      return;
    }
    if (!this->InstancePoseTexture || state != this->PoseState)
    {
      this->PoseState = state;
      this->ValidPoses.clear();
      std::vector<float> texels(
        static_cast<std::size_t>(bones) * treeremodel::tables::pose::Floats);
      for (int b = 0; b < bones; ++b)
      {
        float* t = texels.data() + static_cast<std::size_t>(b) * treeremodel::tables::pose::Floats;
        t[0] = t[5] = t[10] = 1.0f; // identity rows of [R | t]
      }
      for (vtkDataArray* poses : distinct)
      {
        std::string error;
        if (!treeremodel::ValidateBonePoses(poses, bones, error))
        {
          if (!this->WarnedInstancePoses)
          {
            vtkWarningMacro(<< "Bone poses of a forest instance ignored (" << error
                            << "); drawing it in the rest pose.");
            this->WarnedInstancePoses = true;
          }
          continue;
        }
        const std::vector<float> packed =
          treeremodel::PackPoseTable(poses, bones, this->Tables->ModelScale);
        this->ValidPoses[poses] = static_cast<int>(
          texels.size() / static_cast<std::size_t>(treeremodel::tables::pose::Floats));
        texels.insert(texels.end(), packed.begin(), packed.end());
      }
      treeremodel::UploadBufferTexture(
        this->InstancePoseBuffer, this->InstancePoseTexture, renWin, texels);
      ++this->PoseUploads;
      this->PoseArrays = static_cast<vtkIdType>(this->ValidPoses.size());
    }
    for (ForestInstance& instance : *this->Instances)
    {
      auto found = instance.Poses ? this->ValidPoses.find(instance.Poses) : this->ValidPoses.end();
      instance.PoseBase = found != this->ValidPoses.end() ? found->second : 0;
    }
    this->InstancePosed = !this->ValidPoses.empty();
  }

  // The instances to draw (in the view frustum, some face within its level's cull
  // distance) into InstanceTexels, and the patch runs culled for all of them.
  void ChooseInstances(vtkRenderer* ren, vtkActor* act)
  {
    const std::vector<treeremodel::PatchRun>& runs = this->Tables->Runs;
    this->RunsCulled.assign(runs.size(), 1);
    this->InstanceTexels.clear();
    this->Classes.clear();
    std::map<std::vector<char>, std::vector<float>> classes; // culled runs -> records
    std::vector<char> mask(runs.size(), 0);
    vtkCamera* camera = ren->GetActiveCamera();
    double planes[24];
    camera->GetFrustumPlanes(ren->GetTiledAspectRatio(), planes);
    vtkNew<vtkMatrix4x4> world, eye;
    double sphere[4] = { 0.0, 0.0, 0.0, 1.0 };
    double radius = 0.0;
    if (!this->RestSphere(sphere, radius))
    {
      return;
    }
    // posed instances may reach farther: their bounds come from the forest mapper
    const std::vector<double> cull = treeremodel::RunCullDistances(runs, this->Parameters);
    const std::vector<ForestInstance>& instances = *this->Instances;
    this->Chosen.assign(instances.size(), 0);
    for (std::size_t k = 0; k < instances.size(); ++k)
    {
      if (this->SingleInstance >= 0 && static_cast<long>(k) != this->SingleInstance)
      {
        continue;
      }
      const ForestInstance& instance = instances[k];
      vtkMatrix4x4::Multiply4x4(act->GetMatrix(), instance.Placement, world);
      double centre[4];
      world->MultiplyPoint(sphere, centre);
      const double worldRadius =
        treeremodel::LargestStretch(world->GetData()) * radius * this->PoseReach;
      bool inside = true;
      for (int p = 0; p < 6 && inside; ++p)
      {
        const double* n = planes + 4 * p;
        inside = n[0] * centre[0] + n[1] * centre[1] + n[2] * centre[2] + n[3] >= -worldRadius;
      }
      if (!inside || !this->CullRuns(camera, world, eye, cull, mask))
      {
        continue;
      }
      this->Chosen[k] = 1;
      std::vector<float>& records = classes[mask];
      const std::size_t at = records.size();
      records.resize(at + treeremodel::instance::Floats, 0.0f);
      float* t = records.data() + at;
      for (int i = 0; i < 3; ++i)
      {
        for (int j = 0; j < 4; ++j)
        {
          t[treeremodel::instance::Rows + 4 * i + j] =
            static_cast<float>(instance.Placement->GetElement(i, j));
        }
      }
      t[treeremodel::instance::PoseBase] = static_cast<float>(instance.PoseBase);
    }
    this->StoreClasses(classes);
  }

  // The sphere about the padded rest-pose bounds; false while they are not set.
  bool RestSphere(double sphere[4], double& radius)
  {
    double b[6];
    this->GetBounds(b); // padded, rest pose
    if (!vtkMath::AreBoundsInitialized(b))
    {
      return false;
    }
    for (int i = 0; i < 3; ++i)
    {
      sphere[i] = 0.5 * (b[2 * i] + b[2 * i + 1]);
      radius += 0.25 * (b[2 * i + 1] - b[2 * i]) * (b[2 * i + 1] - b[2 * i]);
    }
    radius = std::sqrt(radius);
    return true;
  }

  // The patch runs one instance (model-to-world `world`) culls into `mask`
  // (treeremodel::CullRunsInto, the tessellation mapper's test with this instance's
  // matrices); whether it draws any. Without cull distances every run is drawn and `mask`
  // is left as it is (all 0). `eye`: scratch for the model-to-eye matrix.
  bool CullRuns(vtkCamera* camera,
    vtkMatrix4x4* world,
    vtkMatrix4x4* eye,
    const std::vector<double>& cull,
    std::vector<char>& mask)
  {
    if (this->Parameters.LevelCullDistances.empty())
    {
      return true;
    }
    vtkMatrix4x4::Multiply4x4(camera->GetModelViewTransformMatrix(), world, eye);
    return treeremodel::CullRunsInto(this->Tables->Runs, eye->GetData(), cull, mask);
  }

  // Instances whose same runs are culled are drawn together, so that no instance
  // submits the patches it culls; past MaxClasses the smallest classes are merged
  // (a run then drawn where any of them draws it).
  void StoreClasses(const std::map<std::vector<char>, std::vector<float>>& classes)
  {
    const std::vector<treeremodel::PatchRun>& runs = this->Tables->Runs;
    std::vector<std::pair<std::vector<char>, std::vector<float>>> sorted(
      classes.begin(), classes.end());
    std::stable_sort(sorted.begin(),
      sorted.end(),
      [](const auto& a, const auto& b) { return a.second.size() > b.second.size(); });
    constexpr std::size_t MaxClasses = 16;
    for (std::size_t k = MaxClasses; k < sorted.size(); ++k)
    {
      auto& into = sorted[MaxClasses - 1];
      for (std::size_t r = 0; r < runs.size(); ++r)
      {
        into.first[r] = into.first[r] && sorted[k].first[r] ? 1 : 0;
      }
      into.second.insert(into.second.end(), sorted[k].second.begin(), sorted[k].second.end());
    }
    sorted.resize(std::min(sorted.size(), MaxClasses));
    for (auto& c : sorted)
    {
      CullClass cls;
      cls.First =
        static_cast<vtkIdType>(this->InstanceTexels.size() / treeremodel::instance::Floats);
      cls.Count = static_cast<vtkIdType>(c.second.size() / treeremodel::instance::Floats);
      cls.Culled = std::move(c.first);
      for (std::size_t r = 0; r < runs.size(); ++r)
      {
        this->RunsCulled[r] = this->RunsCulled[r] && cls.Culled[r] ? 1 : 0;
      }
      this->InstanceTexels.insert(this->InstanceTexels.end(), c.second.begin(), c.second.end());
      this->Classes.push_back(std::move(cls));
    }
    this->InstancesDrawn =
      static_cast<vtkIdType>(this->InstanceTexels.size() / treeremodel::instance::Floats);
  }

public:
  /// Posed instances reach up to this many times the rest sphere (from the forest
  /// mapper's posed bounds), for the frustum test.
  double PoseReach = 1.0;

private:
  struct CullClass
  {
    vtkIdType First = 0, Count = 0; // records in InstanceTexels
    std::vector<char> Culled;       // per patch run
  };
  std::vector<float> InstanceTexels;
  std::vector<CullClass> Classes;
  std::vector<char> RunsCulled;            // culled for every class
  vtkShaderProgram* DrawProgram = nullptr; // the program of the draw in progress
  std::vector<std::uintptr_t> PoseState;
  std::map<vtkDataArray*, int> ValidPoses; // first bone of each valid pose array
  vtkSmartPointer<vtkOpenGLBufferObject> InstanceBuffer;
  vtkSmartPointer<vtkTextureObject> InstanceTexture;
  vtkSmartPointer<vtkOpenGLBufferObject> InstancePoseBuffer;
  vtkSmartPointer<vtkTextureObject> InstancePoseTexture;
  bool InstancePosed = false;
  bool WarnedInstancePoses = false;
  bool InstanceTexturesActive = false;
};
vtkStandardNewMacro(vtkTreeForestHelper);

//------------------------------------------------------------------------------
// Draws the leaves of every drawn instance of one leaf geometry: a vtkTreeLeafMapper whose
// vertex stage takes the TREE_LEAF_INSTANCED path (placement, eye, pose base and flutter
// phase per instance from a buffer texture), with one instanced draw.
class vtkTreeForestLeafHelper : public vtkTreeLeafMapper
{
public:
  static vtkTreeForestLeafHelper* New();
  vtkTypeMacro(vtkTreeForestLeafHelper, vtkTreeLeafMapper);

  static constexpr int RecordFloats = treeremodel::leafinstance::Floats;
  struct Record
  {
    vtkIdType Block = -1;
    double Eye[3] = { 0.0, 0.0, 0.0 }; // in the source's coordinates
    double ToWorld = 1.0;
    std::array<float, RecordFloats> Texels{};
  };
  std::vector<Record> Records;           // the instances to draw this frame
  std::vector<vtkIdType> InstanceLeaves; // per record: leaves drawn by the last draw
  vtkTextureObject* BarkPoses = nullptr; // the bark's pose table (null: rest pose)
  double PoseScale = 1.0;
  double FlutterAngle = 0.0; // min(1, amplitude x strength)
  double FlutterTurn = 0.0;  // 2 pi frequency time, modulo 2 pi

  /// Per-point flutter axes and phases for `seed` in the leaves' vertex buffer.
  void UseFlutter(unsigned int seed) { this->SetFlutterAttributes(true, seed); }

  vtkTreeForestLeafHelper()
  {
    this->MapDataArrayToVertexAttribute(
      "leafFlutter", "LeafFlutter", vtkDataObject::FIELD_ASSOCIATION_POINTS, -1);
  }

  void ReleaseGraphicsResources(vtkWindow* win) override
  {
    if (this->InstanceTexture)
    {
      this->InstanceTexture->ReleaseGraphicsResources(win);
      this->InstanceTexture = nullptr;
    }
    if (this->InstanceBuffer)
    {
      this->InstanceBuffer->ReleaseGraphicsResources();
      this->InstanceBuffer = nullptr;
    }
    this->Superclass::ReleaseGraphicsResources(win);
  }

protected:
  std::string GetShaderDefines() override
  {
    return "#define TREE_LEAF_INSTANCED 1\n" + treeremodel::LeafInstanceLayoutGLSLDefines();
  }

  void CountDrawnLeaves(vtkRenderer*, vtkActor*) override
  {
    this->ResetLeafCounts();
    this->InstanceLeaves.clear();
    for (const Record& r : this->Records)
    {
      this->InstanceLeaves.push_back(this->AccumulateLeafCounts(r.Eye, r.ToWorld));
    }
  }

  void RenderPieceStart(vtkRenderer* ren, vtkActor* act) override
  {
    this->Superclass::RenderPieceStart(ren, act);
    std::vector<float> texels;
    texels.reserve(this->Records.size() * RecordFloats);
    for (const Record& r : this->Records)
    {
      texels.insert(texels.end(), r.Texels.begin(), r.Texels.end());
    }
    treeremodel::UploadBufferTexture(this->InstanceBuffer,
      this->InstanceTexture,
      static_cast<vtkOpenGLRenderWindow*>(ren->GetRenderWindow()),
      texels);
    this->InstanceTexture->Activate();
    if (this->BarkPoses)
    {
      this->BarkPoses->Activate();
    }
  }

  void RenderPieceFinish(vtkRenderer* ren, vtkActor* act) override
  {
    if (this->BarkPoses)
    {
      this->BarkPoses->Deactivate();
    }
    this->InstanceTexture->Deactivate();
    this->Superclass::RenderPieceFinish(ren, act);
  }

  void SetMapperShaderParameters(vtkOpenGLHelper& cellBO, vtkRenderer* ren, vtkActor* act) override
  {
    this->Superclass::SetMapperShaderParameters(cellBO, ren, act);
    vtkShaderProgram* program = cellBO.Program;
    if (!program || !program->IsUniformUsed("leafInstances"))
    {
      return;
    }
    this->DrawProgram = program;
    program->SetUniformi("leafInstances", this->InstanceTexture->GetTextureUnit());
    program->SetUniformi("leafInstanceBase", 0);
    if (program->IsUniformUsed("leafPoses"))
    {
      if (this->BarkPoses)
      {
        program->SetUniformi("leafPoses", this->BarkPoses->GetTextureUnit());
      }
      program->SetUniformi("leafPosed", this->BarkPoses ? 1 : 0);
      program->SetUniformf("leafPoseScale", static_cast<float>(1.0 / this->PoseScale));
    }
    program->SetUniformf("leafFlutterAngle", static_cast<float>(this->FlutterAngle));
    program->SetUniformf("leafFlutterTurn", static_cast<float>(this->FlutterTurn));
  }

  // Leaves are polygons: their triangles, once per drawn instance (in batches that keep the
  // instance table within the smallest buffer texture GL allows).
  void RenderPieceDraw(vtkRenderer* ren, vtkActor* act) override
  {
    vtkOpenGLHelper& tris = this->Primitives[PrimitiveTris];
    if (!tris.IBO->IndexCount || this->Records.empty())
    {
      return;
    }
    this->DrawingVertices = false;
    this->UpdateShaders(tris, ren, act);
    tris.IBO->Bind();
    constexpr std::size_t Batch = 65536 / (RecordFloats / treeremodel::tables::FloatsPerTexel);
    for (std::size_t first = 0; first < this->Records.size(); first += Batch)
    {
      if (this->DrawProgram)
      {
        this->DrawProgram->SetUniformi("leafInstanceBase", static_cast<int>(first));
      }
      glDrawElementsInstanced(GL_TRIANGLES,
        static_cast<GLsizei>(tris.IBO->IndexCount),
        GL_UNSIGNED_INT,
        nullptr,
        static_cast<GLsizei>(std::min(Batch, this->Records.size() - first)));
    }
    tris.IBO->Release();
  }

  ~vtkTreeForestLeafHelper() override = default;

private:
  vtkTreeForestLeafHelper(const vtkTreeForestLeafHelper&) = delete;
  void operator=(const vtkTreeForestLeafHelper&) = delete;

  vtkShaderProgram* DrawProgram = nullptr;
  vtkSmartPointer<vtkOpenGLBufferObject> InstanceBuffer;
  vtkSmartPointer<vtkTextureObject> InstanceTexture;
};
vtkStandardNewMacro(vtkTreeForestLeafHelper);

// One leaf geometry of a source tree's instances (shallow copies share it).
struct ForestLeafGroup
{
  vtkSmartPointer<vtkTreeForestLeafHelper> Helper;
  vtkNew<vtkPolyData> Source; // the shared leaves, without per-instance arrays
  std::vector<std::uintptr_t> SourceState;
  std::vector<std::size_t> Members; // indices into the group's instances
  bool Seen = false;
};

//------------------------------------------------------------------------------
struct vtkTreeForestMapper::Group
{
  vtkSmartPointer<vtkTreeForestHelper> Helper;
  vtkNew<vtkPolyData> Source; // the shared geometry, without per-instance arrays
  std::vector<std::uintptr_t> SourceState;
  std::vector<ForestInstance> Instances;
  vtkIdType SourceId = -1;
  vtkIdType FirstBlock = 0;
  bool Seen = false;
  // the standard path: one draw per instance, each with its own actor (the actor caches
  // its matrices)
  std::vector<vtkSmartPointer<vtkActor>> Proxies;
  // the instances' leaves, by the points and bone table they share
  std::map<std::pair<std::uintptr_t, std::uintptr_t>, std::unique_ptr<ForestLeafGroup>> Leaves;
};

// The leaves' look: an actor set up by vtkTreeLeafMapper::SetUpLeafActor, its matrix the
// forest actor's.
struct vtkTreeForestMapper::LeafLook
{
  vtkNew<vtkActor> Actor;
  vtkNew<vtkMatrix4x4> Matrix;
  vtkTexture* Texture = nullptr; // as set up, compared only
  bool Ready = false;
};

vtkStandardNewMacro(vtkTreeForestMapper);

vtkTreeForestMapper::vtkTreeForestMapper()
  : Look(std::make_unique<LeafLook>())
{
  this->SetNumberOfInputPorts(2);
}
vtkTreeForestMapper::~vtkTreeForestMapper() = default;

int vtkTreeForestMapper::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPartitionedDataSetCollection");
  if (port == 1)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

void vtkTreeForestMapper::SetLeavesConnection(vtkAlgorithmOutput* output)
{
  this->SetInputConnection(1, output);
}

void vtkTreeForestMapper::SetLeavesData(vtkDataObject* leaves)
{
  this->SetInputDataObject(1, leaves);
}

vtkPartitionedDataSetCollection* vtkTreeForestMapper::GetLeaves()
{
  return this->GetNumberOfInputConnections(1) > 0
    ? vtkPartitionedDataSetCollection::SafeDownCast(this->GetInputDataObject(1, 0))
    : nullptr;
}

void vtkTreeForestMapper::SetLeafTexture(vtkTexture* texture)
{
  if (this->LeafTexture != texture)
  {
    this->LeafTexture = texture;
    this->Modified();
  }
}

vtkTexture* vtkTreeForestMapper::GetLeafTexture()
{
  return this->LeafTexture;
}

double vtkTreeForestMapper::GetInstanceFlutterPhase(vtkIdType id)
{
  const double golden = 0.6180339887498949;
  const double f = static_cast<double>(id + 1) * golden;
  return 2.0 * vtkMath::Pi() * (f - std::floor(f));
}

vtkPartitionedDataSetCollection* vtkTreeForestMapper::GetInput()
{
  return vtkPartitionedDataSetCollection::SafeDownCast(this->GetInputDataObject(0, 0));
}

//------------------------------------------------------------------------------
namespace
{
// What grouping depends on, block by block: each partition's type, geometry, arrays
// (their objects and times) and placement, but not its poses nor the partition object
// itself (a re-executed vtkWindAnimator makes new ones sharing all of these).
std::vector<std::uintptr_t> ForestStructure(vtkPartitionedDataSetCollection* forest)
{
  std::vector<std::uintptr_t> state;
  const unsigned int blocks = forest ? forest->GetNumberOfPartitionedDataSets() : 0;
  state.push_back(blocks);
  for (unsigned int i = 0; i < blocks; ++i)
  {
    vtkPartitionedDataSet* block = forest->GetPartitionedDataSet(i);
    const unsigned int parts = block ? block->GetNumberOfPartitions() : 0;
    state.push_back(parts);
    for (unsigned int p = 0; p < parts; ++p)
    {
      vtkDataObject* part = block->GetPartition(p);
      auto* tree = vtkPolyData::SafeDownCast(part);
      if (!tree)
      {
        state.push_back(reinterpret_cast<std::uintptr_t>(part)); // reported by its object
        continue;
      }
      treeremodel::AppendPolyDataState(state, tree, treeremodel::IsBonePoseArray);
    }
  }
  return state;
}

// Whether the linear part of `m` is a rotation (or reflection) times a uniform scale: its
// columns are orthogonal and of one length (to 1e-6 relative), and their lengths.
bool IsSimilarity(const vtkMatrix4x4* m, double lengths[3])
{
  double gram[3][3];
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      gram[a][b] = 0.0;
      for (int i = 0; i < 3; ++i)
      {
        gram[a][b] += m->GetElement(i, a) * m->GetElement(i, b);
      }
    }
    lengths[a] = std::sqrt(gram[a][a]);
  }
  const double s2 = (gram[0][0] + gram[1][1] + gram[2][2]) / 3.0;
  for (int a = 0; a < 3; ++a)
  {
    for (int b = 0; b < 3; ++b)
    {
      if (std::fabs(gram[a][b] - (a == b ? s2 : 0.0)) > 1e-6 * s2)
      {
        return false;
      }
    }
  }
  return s2 > 0.0;
}

// How the errors name a block: its index, name and, where a subset of a forest no longer
// numbers it by block, the tree's own ForestTreeId.
std::string BlockName(vtkPartitionedDataSetCollection* forest, unsigned int i, vtkPolyData* tree)
{
  std::string text = "forest block " + std::to_string(i);
  std::vector<std::string> labels;
  vtkInformation* meta = forest->HasMetaData(i) ? forest->GetMetaData(i) : nullptr;
  if (meta && meta->Has(vtkCompositeDataSet::NAME()))
  {
    labels.emplace_back(meta->Get(vtkCompositeDataSet::NAME()));
  }
  vtkFieldData* data = tree ? tree->GetFieldData() : nullptr;
  vtkDataArray* id = data ? data->GetArray(arrays::ForestTreeId) : nullptr;
  if (id && id->GetNumberOfTuples() > 0 && id->GetTuple1(0) != static_cast<double>(i))
  {
    labels.push_back(std::string(arrays::ForestTreeId) + " " +
      std::to_string(static_cast<long long>(id->GetTuple1(0))));
  }
  for (std::size_t l = 0; l < labels.size(); ++l)
  {
    text += (l == 0 ? " (" : ", ") + labels[l] + (l + 1 == labels.size() ? ")" : "");
  }
  return text;
}

// A tree's TreePlacement into `placement` (identity without one); false, with the reason, for
// one the mapper cannot draw.
bool ReadPlacement(vtkFieldData* fd, vtkMatrix4x4* placement, std::string& error)
{
  vtkDataArray* m = fd ? fd->GetArray(arrays::TreePlacement) : nullptr;
  if (!m)
  {
    return true;
  }
  bool ok = m->GetNumberOfComponents() == 16 && m->GetNumberOfTuples() == 1;
  double values[16] = { 0.0 };
  if (ok)
  {
    m->GetTuple(0, values);
    for (double v : values)
    {
      ok = ok && std::isfinite(v);
    }
    ok = ok && values[12] == 0.0 && values[13] == 0.0 && values[14] == 0.0 && values[15] == 1.0;
  }
  if (ok)
  {
    placement->DeepCopy(values);
    ok = placement->Determinant() != 0.0;
  }
  if (!ok)
  {
    error = std::string(arrays::TreePlacement) +
      " is not one finite affine 4 x 4 matrix (16 components, 1 tuple, last row 0 0 0 1, "
      "invertible); not drawn.";
    return false;
  }
  double lengths[3];
  if (!IsSimilarity(placement, lengths))
  {
    std::ostringstream text;
    text << arrays::TreePlacement << " scales unevenly or shears (its axes have lengths "
         << lengths[0] << ", " << lengths[1] << ", " << lengths[2]
         << "); the forest mapper's normals and culling need a rotation, "
         << "a uniform scale and a translation; not drawn.";
    error = text.str();
    return false;
  }
  return true;
}
}

void vtkTreeForestMapper::BuildGroups()
{
  for (auto& entry : this->Groups)
  {
    entry.second->Instances.clear();
    entry.second->Seen = false;
  }
  this->Order.clear();
  vtkPartitionedDataSetCollection* forest = this->GetInput();
  const unsigned int blocks = forest ? forest->GetNumberOfPartitionedDataSets() : 0;
  for (unsigned int i = 0; i < blocks; ++i)
  {
    vtkPartitionedDataSet* block = forest->GetPartitionedDataSet(i);
    const unsigned int parts = block ? block->GetNumberOfPartitions() : 0;
    for (unsigned int p = 0; p < parts; ++p)
    {
      auto* tree = vtkPolyData::SafeDownCast(block->GetPartition(p));
      if (!tree)
      {
        if (block->GetPartition(p))
        {
          vtkErrorMacro(<< BlockName(forest, i, tree) << ": a "
                        << block->GetPartition(p)->GetClassName()
                        << ", not a vtkPolyData tree; not drawn.");
        }
        continue;
      }
      if (!tree->GetPoints() || tree->GetNumberOfPoints() == 0)
      {
        continue;
      }
      vtkFieldData* fd = tree->GetFieldData();
      vtkNew<vtkMatrix4x4> placement;
      std::string error;
      if (!ReadPlacement(fd, placement, error))
      {
        vtkErrorMacro(<< BlockName(forest, i, tree) << ": " << error);
        continue;
      }
      ForestInstance instance;
      instance.Block = i;
      instance.Partition = p;
      instance.Placement = placement;
      instance.Poses = fd ? fd->GetArray(arrays::BonePose) : nullptr;
      vtkDataArray* id = fd ? fd->GetArray(arrays::ForestTreeId) : nullptr;
      instance.TreeId = id && id->GetNumberOfTuples() > 0 ? static_cast<vtkIdType>(id->GetTuple1(0))
                                                          : static_cast<vtkIdType>(i);
      this->GroupOf(tree, i)->Instances.push_back(instance);
    }
  }
  this->BuildLeafGroups();
  // drop the source trees that are gone
  for (auto it = this->Groups.begin(); it != this->Groups.end();)
  {
    if (!it->second->Seen)
    {
      this->RetiredTableUploads += it->second->Helper->GetNumberOfTableUploads();
      this->RetiredPoseUploads += it->second->Helper->PoseUploads;
      it = this->Groups.erase(it);
    }
    else
    {
      ++it;
    }
  }
}

vtkTreeForestMapper::Group* vtkTreeForestMapper::GroupOf(vtkPolyData* tree, unsigned int block)
{
  vtkFieldData* fd = tree->GetFieldData();
  vtkDataArray* sourceIds = fd ? fd->GetArray(arrays::TreeSourceId) : nullptr;
  const bool hasId = sourceIds && sourceIds->GetNumberOfTuples() >= 1;
  const std::pair<int, std::uintptr_t> key = hasId
    ? std::make_pair(0, static_cast<std::uintptr_t>(sourceIds->GetTuple1(0)))
    : std::make_pair(1, reinterpret_cast<std::uintptr_t>(tree->GetPoints()));
  std::unique_ptr<Group>& group = this->Groups[key];
  if (!group)
  {
    group = std::make_unique<Group>();
    group->Helper = vtkSmartPointer<vtkTreeForestHelper>::New();
    group->Helper->Instances = &group->Instances;
    group->Helper->SetInputData(group->Source);
    group->Helper->SetParametersFrom(this->Parameters);
  }
  if (group->Seen)
  {
    return group.get();
  }
  group->Seen = true;
  group->FirstBlock = block;
  group->SourceId = hasId ? static_cast<vtkIdType>(sourceIds->GetTuple1(0)) : -1;
  this->Order.push_back(group.get());
  // The shared geometry: replaced only when what it is made of changes, so the
  // helper's tables and vertex buffers stay while instances are re-posed.
  std::vector<std::uintptr_t> state;
  treeremodel::AppendPolyDataState(state, tree, IsPerInstanceArray);
  if (state != group->SourceState)
  {
    group->SourceState = state;
    group->Source->ShallowCopy(tree);
    vtkNew<vtkFieldData> shared;
    for (int a = 0; fd && a < fd->GetNumberOfArrays(); ++a)
    {
      if (!IsPerInstanceArray(fd->GetAbstractArray(a)->GetName()))
      {
        shared->AddArray(fd->GetAbstractArray(a));
      }
    }
    group->Source->SetFieldData(shared);
  }
  return group.get();
}

void vtkTreeForestMapper::RefreshPoses()
{
  vtkPartitionedDataSetCollection* forest = this->GetInput();
  for (Group* group : this->Order)
  {
    for (ForestInstance& instance : group->Instances)
    {
      vtkFieldData* fd =
        forest->GetPartition(static_cast<unsigned int>(instance.Block), instance.Partition)
          ->GetFieldData();
      instance.Poses = fd ? fd->GetArray(arrays::BonePose) : nullptr;
      if (instance.Leaves)
      {
        // same structure, maybe new partitions (re-posed leaves)
        instance.Leaves = vtkPolyData::SafeDownCast(this->GetLeaves()->GetPartition(
          static_cast<unsigned int>(instance.Block), instance.Partition));
      }
    }
  }
}

void vtkTreeForestMapper::BuildLeafGroups()
{
  for (Group* group : this->Order)
  {
    for (auto& entry : group->Leaves)
    {
      entry.second->Members.clear();
      entry.second->Seen = false;
    }
  }
  vtkPartitionedDataSetCollection* forest = this->GetInput();
  vtkPartitionedDataSetCollection* leaves = this->DrawLeaves ? this->GetLeaves() : nullptr;
  const unsigned int blocks = leaves ? leaves->GetNumberOfPartitionedDataSets() : 0;
  if (leaves && blocks != forest->GetNumberOfPartitionedDataSets())
  {
    vtkErrorMacro(<< "The forest's leaves have " << blocks << " blocks, the forest "
                  << forest->GetNumberOfPartitionedDataSets()
                  << ": they are not the same forest's; no leaves drawn.");
  }
  std::set<std::pair<std::uintptr_t, std::uintptr_t>> refused; // reported once
  for (Group* group : this->Order)
  {
    const vtkIdType bones = group->Source->GetFieldData()->GetArray(arrays::BoneStart)
      ? group->Source->GetFieldData()->GetArray(arrays::BoneStart)->GetNumberOfTuples()
      : -1;
    for (std::size_t k = 0; k < group->Instances.size(); ++k)
    {
      ForestInstance& instance = group->Instances[k];
      instance.Leaves = nullptr;
      if (!leaves || blocks != forest->GetNumberOfPartitionedDataSets())
      {
        continue;
      }
      const auto block = static_cast<unsigned int>(instance.Block);
      vtkDataObject* part = leaves->GetPartitionedDataSet(block) &&
          instance.Partition < leaves->GetPartitionedDataSet(block)->GetNumberOfPartitions()
        ? leaves->GetPartition(block, instance.Partition)
        : nullptr;
      auto* tree = vtkPolyData::SafeDownCast(part);
      if (!tree || tree->GetNumberOfCells() == 0)
      {
        if (part && !tree)
        {
          vtkErrorMacro(<< "Leaves of " << BlockName(leaves, block, nullptr) << ": a "
                        << part->GetClassName() << ", not vtkPolyData leaves; not drawn.");
        }
        continue; // a tree without leaves
      }
      // Checked once per geometry: the remodeler's leaves of one source share their points.
      const auto key = std::make_pair(reinterpret_cast<std::uintptr_t>(tree->GetPoints()),
        reinterpret_cast<std::uintptr_t>(tree->GetFieldData()->GetArray(arrays::BoneStart)));
      if (refused.count(key))
      {
        continue;
      }
      std::unique_ptr<ForestLeafGroup>& leafGroup = group->Leaves[key];
      if (!leafGroup || !leafGroup->Seen)
      {
        std::string error;
        vtkDataArray* start = tree->GetFieldData()->GetArray(arrays::BoneStart);
        const bool valid = treeremodel::ValidateRemodelledTree(tree,
          treeremodel::TreePoints | treeremodel::TreeCells | treeremodel::TreePointBones,
          error);
        if (valid && (!start || start->GetNumberOfTuples() != bones))
        {
          error = "their bone table (" + std::to_string(start ? start->GetNumberOfTuples() : 0) +
            " bones) is not their tree's (" + std::to_string(bones) + " bones)";
        }
        if (!error.empty())
        {
          vtkErrorMacro(<< "Leaves of " << BlockName(leaves, block, tree) << ": " << error
                        << "; these leaves are not drawn (the bark is).");
          group->Leaves.erase(key);
          refused.insert(key);
          continue;
        }
        if (!leafGroup)
        {
          leafGroup = std::make_unique<ForestLeafGroup>();
          leafGroup->Helper = vtkSmartPointer<vtkTreeForestLeafHelper>::New();
          leafGroup->Helper->SetInputData(leafGroup->Source);
        }
        leafGroup->Seen = true;
        std::vector<std::uintptr_t> state;
        treeremodel::AppendPolyDataState(state, tree, IsPerInstanceArray);
        if (state != leafGroup->SourceState)
        {
          leafGroup->SourceState = state;
          leafGroup->Source->ShallowCopy(tree);
          vtkNew<vtkFieldData> shared;
          vtkFieldData* fd = tree->GetFieldData();
          for (int a = 0; fd && a < fd->GetNumberOfArrays(); ++a)
          {
            if (!IsPerInstanceArray(fd->GetAbstractArray(a)->GetName()))
            {
              shared->AddArray(fd->GetAbstractArray(a));
            }
          }
          leafGroup->Source->SetFieldData(shared);
        }
      }
      leafGroup->Members.push_back(k);
      instance.Leaves = tree;
    }
    for (auto it = group->Leaves.begin(); it != group->Leaves.end();)
    {
      it = it->second->Seen ? std::next(it) : group->Leaves.erase(it);
    }
  }
}

void vtkTreeForestMapper::UpdateInputs()
{
  if (this->Static)
  {
    return;
  }
  for (int port = 0; port < 2; ++port)
  {
    if (this->GetNumberOfInputConnections(port) > 0)
    {
      this->GetInputAlgorithm(port, 0)->Update();
    }
  }
}

void vtkTreeForestMapper::UpdateGroups()
{
  vtkPartitionedDataSetCollection* forest = this->GetInput();
  vtkPartitionedDataSetCollection* leaves = this->DrawLeaves ? this->GetLeaves() : nullptr;
  // A re-executed filter modifies its output collection; one editing a tree in place (or
  // writing poses into their array) modifies only that tree: both times are watched, of the
  // bark and of the leaves.
  vtkMTimeType inputTime = 0;
  vtkMTimeType blocksTime = 0;
  for (vtkPartitionedDataSetCollection* collection : { forest, leaves })
  {
    inputTime = std::max(inputTime, collection ? collection->GetMTime() : 0);
    const unsigned int blocks = collection ? collection->GetNumberOfPartitionedDataSets() : 0;
    for (unsigned int i = 0; i < blocks; ++i)
    {
      if (vtkPartitionedDataSet* block = collection->GetPartitionedDataSet(i))
      {
        blocksTime = std::max(blocksTime, block->GetMTime());
        for (unsigned int p = 0; p < block->GetNumberOfPartitions(); ++p)
        {
          if (vtkDataObject* part = block->GetPartition(p))
          {
            blocksTime = std::max(blocksTime, part->GetMTime());
          }
        }
      }
    }
  }
  if (this->GroupBuilds == 0 || forest != this->GroupedInput || leaves != this->GroupedLeaves ||
    inputTime != this->GroupedInputTime || blocksTime != this->GroupedBlocksTime)
  {
    std::vector<std::uintptr_t> structure = ForestStructure(forest);
    const std::vector<std::uintptr_t> leafStructure = ForestStructure(leaves);
    structure.push_back(reinterpret_cast<std::uintptr_t>(leaves));
    structure.insert(structure.end(), leafStructure.begin(), leafStructure.end());
    if (this->GroupBuilds == 0 || structure != this->GroupedStructure)
    {
      this->GroupedStructure = std::move(structure);
      this->BuildGroups();
      ++this->GroupBuilds;
    }
    else
    {
      this->RefreshPoses();
    }
    this->GroupedInput = forest;
    this->GroupedLeaves = leaves;
    this->GroupedInputTime = inputTime;
    this->GroupedBlocksTime = blocksTime;
  }
  // parameters, to every helper when they change
  const bool sync = this->ParametersSyncTime < this->GetMTime();
  for (Group* group : this->Order)
  {
    if (sync)
    {
      group->Helper->SetParametersFrom(this->Parameters);
    }
    group->Helper->SetTessellation(this->Tessellation);
    group->Helper->SetScalarVisibility(this->ScalarVisibility);
    group->Helper->SetStatic(this->Static);
  }
  if (sync)
  {
    this->ParametersSyncTime.Modified();
  }
}

//------------------------------------------------------------------------------
namespace
{
// Bounds b through matrix m (its eight corners).
void TransformBounds(const double b[6], vtkMatrix4x4* m, double out[6])
{
  vtkMath::UninitializeBounds(out);
  out[0] = out[2] = out[4] = VTK_DOUBLE_MAX;
  out[1] = out[3] = out[5] = -VTK_DOUBLE_MAX;
  for (int c = 0; c < 8; ++c)
  {
    const double p[4] = { b[c & 1], b[2 + ((c >> 1) & 1)], b[4 + ((c >> 2) & 1)], 1.0 };
    double q[4];
    m->MultiplyPoint(p, q);
    for (int i = 0; i < 3; ++i)
    {
      out[2 * i] = std::min(out[2 * i], q[i]);
      out[2 * i + 1] = std::max(out[2 * i + 1], q[i]);
    }
  }
}

// The helper's bounds of its source with the instance's poses (rest pose without).
void SourceBounds(vtkTreeTessellationMapper* helper, vtkDataArray* poses, double b[6])
{
  helper->SetBonePoses(poses);
  helper->GetBounds(b);
  helper->SetBonePoses(nullptr);
}
}

bool vtkTreeForestMapper::GetInstanceBounds(vtkIdType block, double bounds[6])
{
  vtkMath::UninitializeBounds(bounds);
  this->UpdateInputs();
  this->UpdateGroups();
  for (Group* group : this->Order)
  {
    for (const ForestInstance& instance : group->Instances)
    {
      if (instance.Block == block)
      {
        double b[6];
        SourceBounds(group->Helper, instance.Poses, b);
        if (!vtkMath::AreBoundsInitialized(b))
        {
          return false;
        }
        TransformBounds(b, instance.Placement, bounds);
        return true;
      }
    }
  }
  return false;
}

double* vtkTreeForestMapper::GetBounds()
{
  this->UpdateInputs();
  this->UpdateGroups();
  // The renderer asks several times a frame; each posed instance's bounds go over its bones.
  const std::array<vtkMTimeType, 4> key = { { static_cast<vtkMTimeType>(this->GroupBuilds),
    this->GroupedInputTime,
    this->GroupedBlocksTime,
    this->GetMTime() } };
  if (this->BoundsCached && key == this->BoundsKey)
  {
    return this->Bounds;
  }
  this->BoundsKey = key;
  this->BoundsCached = true;
  vtkMath::UninitializeBounds(this->Bounds);
  bool any = false;
  for (Group* group : this->Order)
  {
    double rest[6];
    SourceBounds(group->Helper, nullptr, rest);
    if (!vtkMath::AreBoundsInitialized(rest))
    {
      continue;
    }
    for (const ForestInstance& instance : group->Instances)
    {
      double b[6];
      if (instance.Poses)
      {
        SourceBounds(group->Helper, instance.Poses, b);
      }
      else
      {
        std::copy(rest, rest + 6, b);
      }
      double placed[6];
      TransformBounds(b, instance.Placement, placed);
      if (instance.Leaves)
      {
        // the leaves' rest bounds (cards may reach past the twigs' padded bounds)
        double leaves[6];
        TransformBounds(instance.Leaves->GetBounds(), instance.Placement, leaves);
        for (int i = 0; i < 3; ++i)
        {
          placed[2 * i] = std::min(placed[2 * i], leaves[2 * i]);
          placed[2 * i + 1] = std::max(placed[2 * i + 1], leaves[2 * i + 1]);
        }
      }
      for (int i = 0; i < 3; ++i)
      {
        this->Bounds[2 * i] = any ? std::min(this->Bounds[2 * i], placed[2 * i]) : placed[2 * i];
        this->Bounds[2 * i + 1] =
          any ? std::max(this->Bounds[2 * i + 1], placed[2 * i + 1]) : placed[2 * i + 1];
      }
      any = true;
    }
  }
  return this->Bounds;
}

//------------------------------------------------------------------------------
void vtkTreeForestMapper::Render(vtkRenderer* ren, vtkActor* act)
{
  this->UpdateInputs();
  this->UpdateGroups();
  this->Stats.clear();
  this->InstancePrimitives.clear();
  this->InstanceLeaves.clear();
  this->LeafGeometries = 0;
  this->LastDrawTessellated = !this->Order.empty();
  const vtkIdType total = static_cast<vtkIdType>(this->Order.size());
  vtkIdType done = 0;
  for (Group* group : this->Order)
  {
    vtkTreeForestHelper* helper = group->Helper;
    SourceStats stats;
    stats.SourceId = group->SourceId;
    stats.Instances = static_cast<vtkIdType>(group->Instances.size());
    // posed instances may reach beyond the rest sphere that the frustum test uses
    helper->PoseReach = 1.0;
    double rest[6];
    SourceBounds(helper, nullptr, rest);
    if (vtkMath::AreBoundsInitialized(rest))
    {
      const double restDiagonal = std::sqrt(
        vtkMath::Distance2BetweenPoints(std::array<double, 3>{ rest[0], rest[2], rest[4] }.data(),
          std::array<double, 3>{ rest[1], rest[3], rest[5] }.data()));
      const double centre[3] = {
        0.5 * (rest[0] + rest[1]), 0.5 * (rest[2] + rest[3]), 0.5 * (rest[4] + rest[5])
      };
      std::vector<vtkDataArray*> seen;
      for (const ForestInstance& instance : group->Instances)
      {
        if (!instance.Poses || std::find(seen.begin(), seen.end(), instance.Poses) != seen.end())
        {
          continue;
        }
        seen.push_back(instance.Poses);
        double b[6];
        SourceBounds(helper, instance.Poses, b);
        for (int c = 0; c < 8 && restDiagonal > 0.0; ++c)
        {
          const double p[3] = { b[c & 1], b[2 + ((c >> 1) & 1)], b[4 + ((c >> 2) & 1)] };
          helper->PoseReach = std::max(helper->PoseReach,
            2.0 * std::sqrt(vtkMath::Distance2BetweenPoints(p, centre)) / restDiagonal);
        }
      }
    }
    std::vector<char> drawnInstances(group->Instances.size(), 0); // whose leaves to draw
    if (this->PerInstanceStatistics || !helper->WillTessellate(ren, act))
    {
      const bool tessellate = helper->WillTessellate(ren, act);
      for (std::size_t k = 0; k < group->Instances.size(); ++k)
      {
        const ForestInstance& instance = group->Instances[k];
        vtkActor* drawWith = act;
        if (tessellate)
        {
          helper->SingleInstance = static_cast<long>(k);
        }
        else
        {
          // the standard path knows only the actor's matrix
          if (group->Proxies.size() <= k)
          {
            group->Proxies.resize(k + 1);
          }
          vtkSmartPointer<vtkActor>& proxy = group->Proxies[k];
          if (!proxy)
          {
            proxy = vtkSmartPointer<vtkActor>::New();
            proxy->SetUserMatrix(vtkSmartPointer<vtkMatrix4x4>::New());
          }
          vtkNew<vtkMatrix4x4> world;
          vtkMatrix4x4::Multiply4x4(act->GetMatrix(), instance.Placement, world);
          proxy->GetUserMatrix()->DeepCopy(world);
          proxy->SetProperty(act->GetProperty());
          proxy->SetTexture(act->GetTexture());
          drawWith = proxy;
        }
        helper->RenderPiece(ren, drawWith);
        const vtkIdType primitives = std::max<vtkIdType>(helper->GetLastPrimitivesGenerated(), 0);
        const bool drawn = tessellate ? helper->InstancesDrawn > 0 : primitives > 0;
        drawnInstances[k] = drawn ? 1 : 0;
        stats.Drawn += drawn ? 1 : 0;
        stats.Primitives += primitives;
        this->InstancePrimitives[instance.Block] = primitives;
        this->LastDrawTessellated = this->LastDrawTessellated && helper->GetLastDrawTessellated();
      }
      helper->SingleInstance = -1;
    }
    else
    {
      helper->SingleInstance = -1;
      helper->RenderPiece(ren, act);
      if (helper->Chosen.size() == drawnInstances.size())
      {
        drawnInstances = helper->Chosen;
      }
      stats.Drawn = helper->InstancesDrawn;
      stats.PrimitivesFrom = helper;
      this->LastDrawTessellated = this->LastDrawTessellated && helper->GetLastDrawTessellated();
    }
    stats.PoseArrays = helper->PoseArrays;
    if (!group->Leaves.empty())
    {
      const std::array<vtkIdType, 2> leaves = this->RenderLeaves(ren, act, group, drawnInstances);
      stats.Leaves = leaves[0];
      stats.LeafInstances = leaves[1];
    }
    this->Stats.push_back(stats);
    this->UpdateProgress(static_cast<double>(++done) / static_cast<double>(total));
  }
}

//------------------------------------------------------------------------------
std::array<vtkIdType, 2> vtkTreeForestMapper::RenderLeaves(vtkRenderer* ren,
  vtkActor* act,
  Group* group,
  const std::vector<char>& drawn)
{
  LeafLook& look = *this->Look;
  if (!look.Ready || look.Texture != this->LeafTexture.Get())
  {
    vtkTreeLeafMapper::SetUpLeafActor(look.Actor, this->LeafTexture);
    look.Actor->SetUserMatrix(look.Matrix);
    look.Texture = this->LeafTexture.Get();
    look.Ready = true;
  }
  vtkMatrix4x4* actorMatrix = act->GetMatrix();
  bool same = true;
  for (int e = 0; e < 16 && same; ++e)
  {
    same = look.Matrix->GetElement(e / 4, e % 4) == actorMatrix->GetElement(e / 4, e % 4);
  }
  if (!same)
  {
    look.Matrix->DeepCopy(actorMatrix);
  }
  vtkTreeForestHelper* bark = group->Helper;
  const bool tessellated = bark->GetLastDrawTessellated();
  // the forest's time: the animator's, else LeafFlutterTime
  vtkPartitionedDataSetCollection* forest = this->GetInput();
  const double time = forest && forest->GetInformation()->Has(vtkDataObject::DATA_TIME_STEP())
    ? forest->GetInformation()->Get(vtkDataObject::DATA_TIME_STEP())
    : this->LeafFlutterTime;
  const double turn =
    std::fmod(2.0 * vtkMath::Pi() * this->LeafFlutterFrequency * time, 2.0 * vtkMath::Pi());
  double cameraWorld[4] = { 0.0, 0.0, 0.0, 1.0 };
  ren->GetActiveCamera()->GetPosition(cameraWorld);
  vtkNew<vtkMatrix4x4> world, toSource;
  std::array<vtkIdType, 2> counts = { { 0, 0 } }; // leaves drawn, instances that drew theirs
  for (auto& entry : group->Leaves)
  {
    ForestLeafGroup& leaves = *entry.second;
    vtkTreeForestLeafHelper* helper = leaves.Helper;
    helper->Records.clear();
    helper->InstanceLeaves.clear();
    for (std::size_t k : leaves.Members)
    {
      if (!drawn[k])
      {
        continue; // culled with its bark
      }
      const ForestInstance& instance = group->Instances[k];
      vtkTreeForestLeafHelper::Record r;
      r.Block = instance.Block;
      vtkMatrix4x4::Multiply4x4(actorMatrix, instance.Placement, world);
      vtkMatrix4x4::Invert(world, toSource);
      double eye[4];
      toSource->MultiplyPoint(cameraWorld, eye);
      for (int i = 0; i < 3; ++i)
      {
        r.Eye[i] = eye[i] / (eye[3] != 0.0 ? eye[3] : 1.0);
      }
      r.ToWorld = treeremodel::LargestStretch(world->GetData());
      namespace slot = treeremodel::leafinstance;
      auto at = [&r](int field) -> float& { return r.Texels[static_cast<std::size_t>(field)]; };
      for (int i = 0; i < 3; ++i)
      {
        for (int j = 0; j < 4; ++j)
        {
          at(slot::Rows + 4 * i + j) = static_cast<float>(instance.Placement->GetElement(i, j));
        }
        at(slot::Eye + i) = static_cast<float>(r.Eye[i]);
      }
      at(slot::ToWorld) = static_cast<float>(r.ToWorld);
      at(slot::PoseBase) = static_cast<float>(tessellated ? instance.PoseBase : 0);
      at(slot::FlutterPhase) = static_cast<float>(GetInstanceFlutterPhase(instance.TreeId));
      helper->Records.push_back(r);
    }
    if (helper->Records.empty())
    {
      continue;
    }
    ++this->LeafGeometries;
    helper->SetThinningStartDistance(this->LeafThinningStartDistance);
    helper->SetThinningExponent(this->LeafThinningExponent);
    helper->SetThinningMinimumFraction(this->LeafThinningMinimumFraction);
    helper->SetThinningFadeWidth(this->LeafThinningFadeWidth);
    if (tessellated)
    {
      helper->CopyLevelCullDistances(bark); // the leaves go with their twigs
    }
    else
    {
      helper->RemoveAllLevelCullDistances(); // the base meshes keep every twig
    }
    helper->UseFlutter(this->LeafFlutterSeed);
    helper->FlutterAngle = std::min(1.0, this->LeafFlutterAmplitude * this->LeafFlutterStrength);
    helper->FlutterTurn = turn;
    helper->BarkPoses = tessellated ? bark->GetPoseTexture() : nullptr;
    helper->PoseScale = bark->GetPoseScale();
    // as vtkActor::RenderOpaqueGeometry draws an actor
    vtkActor* leafActor = look.Actor;
    leafActor->GetProperty()->Render(leafActor, ren);
    if (vtkTexture* texture = leafActor->GetTexture())
    {
      texture->Render(ren);
    }
    helper->RenderPiece(ren, leafActor);
    leafActor->GetProperty()->PostRender(leafActor, ren);
    if (vtkTexture* texture = leafActor->GetTexture())
    {
      texture->PostRender(ren);
    }
    for (std::size_t r = 0; r < helper->Records.size() && r < helper->InstanceLeaves.size(); ++r)
    {
      counts[0] += helper->InstanceLeaves[r];
      counts[1] += 1;
      this->InstanceLeaves[helper->Records[r].Block] = helper->InstanceLeaves[r];
    }
  }
  return counts;
}

//------------------------------------------------------------------------------
vtkIdType vtkTreeForestMapper::GetLastSourceLeavesDrawn(int s) const
{
  return s >= 0 && s < this->GetNumberOfSourceTrees() ? this->Stats[s].Leaves : 0;
}

vtkIdType vtkTreeForestMapper::GetLastLeavesDrawn() const
{
  vtkIdType n = 0;
  for (const SourceStats& s : this->Stats)
  {
    n += s.Leaves;
  }
  return n;
}

vtkIdType vtkTreeForestMapper::GetLastLeafInstancesDrawn() const
{
  vtkIdType n = 0;
  for (const SourceStats& s : this->Stats)
  {
    n += s.LeafInstances;
  }
  return n;
}

vtkIdType vtkTreeForestMapper::GetLastInstanceLeavesDrawn(vtkIdType block) const
{
  auto it = this->InstanceLeaves.find(block);
  return it != this->InstanceLeaves.end() ? it->second : -1;
}

vtkIdType vtkTreeForestMapper::GetSourceTreeId(int s) const
{
  return s >= 0 && s < this->GetNumberOfSourceTrees() ? this->Stats[s].SourceId : -1;
}

vtkIdType vtkTreeForestMapper::GetSourceInstances(int s) const
{
  return s >= 0 && s < this->GetNumberOfSourceTrees() ? this->Stats[s].Instances : 0;
}

vtkIdType vtkTreeForestMapper::GetLastSourceInstancesDrawn(int s) const
{
  return s >= 0 && s < this->GetNumberOfSourceTrees() ? this->Stats[s].Drawn : 0;
}

vtkIdType vtkTreeForestMapper::PrimitivesOf(const SourceStats& stats)
{
  if (stats.PrimitivesFrom)
  {
    return std::max<vtkIdType>(stats.PrimitivesFrom->GetLastPrimitivesGenerated(), 0);
  }
  return stats.Primitives;
}

vtkIdType vtkTreeForestMapper::GetLastSourcePrimitivesGenerated(int s) const
{
  return s >= 0 && s < this->GetNumberOfSourceTrees() ? PrimitivesOf(this->Stats[s]) : 0;
}

vtkIdType vtkTreeForestMapper::GetLastSourcePoseArrays(int s) const
{
  return s >= 0 && s < this->GetNumberOfSourceTrees() ? this->Stats[s].PoseArrays : 0;
}

vtkIdType vtkTreeForestMapper::GetLastInstancesDrawn() const
{
  vtkIdType n = 0;
  for (const SourceStats& s : this->Stats)
  {
    n += s.Drawn;
  }
  return n;
}

vtkIdType vtkTreeForestMapper::GetLastPrimitivesGenerated() const
{
  vtkIdType n = 0;
  for (const SourceStats& s : this->Stats)
  {
    n += PrimitivesOf(s);
  }
  return n;
}

vtkIdType vtkTreeForestMapper::GetLastInstancePrimitivesGenerated(vtkIdType block) const
{
  auto it = this->InstancePrimitives.find(block);
  return it != this->InstancePrimitives.end() ? it->second : -1;
}

vtkIdType vtkTreeForestMapper::GetNumberOfTableUploads() const
{
  vtkIdType n = this->RetiredTableUploads;
  for (const auto& entry : this->Groups)
  {
    n += entry.second->Helper->GetNumberOfTableUploads();
  }
  return n;
}

vtkIdType vtkTreeForestMapper::GetNumberOfPoseUploads() const
{
  vtkIdType n = this->RetiredPoseUploads;
  for (const auto& entry : this->Groups)
  {
    n += entry.second->Helper->PoseUploads;
  }
  return n;
}

void vtkTreeForestMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  for (auto& entry : this->Groups)
  {
    entry.second->Helper->ReleaseGraphicsResources(win);
    for (auto& leaves : entry.second->Leaves)
    {
      leaves.second->Helper->ReleaseGraphicsResources(win);
    }
  }
  if (this->LeafTexture)
  {
    this->LeafTexture->ReleaseGraphicsResources(win);
  }
  if (vtkTexture* texture = this->Look->Actor->GetTexture())
  {
    texture->ReleaseGraphicsResources(win);
  }
  this->Superclass::ReleaseGraphicsResources(win);
}

void vtkTreeForestMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Tessellation: " << (this->Tessellation ? "On" : "Off") << "\n";
  os << indent << "PerInstanceStatistics: " << (this->PerInstanceStatistics ? "On" : "Off") << "\n";
  os << indent << "DrawLeaves: " << (this->DrawLeaves ? "On" : "Off") << "\n";
  os << indent << "LeafThinningStartDistance: " << this->LeafThinningStartDistance << "\n";
  os << indent << "LeafThinningExponent: " << this->LeafThinningExponent << "\n";
  os << indent << "LeafThinningMinimumFraction: " << this->LeafThinningMinimumFraction << "\n";
  os << indent << "LeafThinningFadeWidth: " << this->LeafThinningFadeWidth << "\n";
  os << indent << "LeafFlutterStrength: " << this->LeafFlutterStrength << "\n";
  os << indent << "LeafFlutterAmplitude: " << this->LeafFlutterAmplitude << "\n";
  os << indent << "LeafFlutterFrequency: " << this->LeafFlutterFrequency << "\n";
  os << indent << "LeafFlutterSeed: " << this->LeafFlutterSeed << "\n";
  os << indent << "LeafFlutterTime: " << this->LeafFlutterTime << "\n";
  treeremodel::PrintRefinementParameters(os, indent, this->Parameters);
  os << indent << "Source trees (last render): " << this->Stats.size() << "\n";
}
