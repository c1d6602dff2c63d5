// SPDX-License-Identifier: BSD-3-Clause
#include "TreeGPUTables.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkImageData.h"
#include "vtkObject.h"
#include "vtkOpenGLBufferObject.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSetGet.h"
#include "vtkShaderProgram.h"
#include "vtkTextureObject.h"
#include "vtk_glew.h"

#include "TreeBufferTexture.h"
#include "TreeDataValidation.h"
#include "TreeRefinement.h"
#include "TreeRefinementParameters.h"
#include "TreeTableLayout.h"
#include "TreeTablePacker.h"

#include <algorithm>
#include <string>
#include <utility>
#include <vector>

namespace treeremodel
{
namespace
{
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
bool TablesFitBufferTextures(const TreeTableTexels& texels, std::string& why)
{
  const std::size_t maxTexels = MaxTexelsPerBuffer();
  constexpr std::size_t floatsPerTexel = tables::FloatsPerTexel;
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
vtkMTimeType TreeGPUTables::TreeDataMTime(vtkPolyData* poly)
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
  for (const char* name : TreeTableCellArrays)
  {
    see(CellArray(poly, name));
  }
  for (const char* name : TreeTableFieldArrays)
  {
    see(FieldArray(poly, name));
  }
  for (const char* name : TreeFaceBoneCellArrays)
  {
    see(CellArray(poly, name));
  }
  for (const char* name : TreeFaceBoneFieldArrays)
  {
    see(FieldArray(poly, name));
  }
  for (const char* name : TreeFaceBonePointArrays)
  {
    see(poly->GetPointData()->GetArray(name));
  }
  return newest;
}

bool TreeGPUTables::IsCurrent(vtkPolyData* poly) const
{
  return poly && this->TreeDataValid && poly == this->TreeDataInput &&
    this->TreeDataTime > TreeDataMTime(poly);
}

bool TreeGPUTables::UpdateTreeData(vtkOpenGLRenderWindow* renWin,
  vtkPolyData* poly,
  std::size_t patchBatch,
  TreeTableSummary& tables)
{
  if (poly == this->TreeDataInput && this->TreeDataTime > TreeDataMTime(poly))
  {
    return this->TreeDataValid;
  }
  this->TreeDataInput = poly;
  this->TreeDataTime.Modified();
  this->TreeDataValid = false;

  TreeTableSummary summary;
  TreeTableTexels texels;
  std::string why;
  if (!PackTreeTables(poly, patchBatch, summary, texels, why) ||
    !TablesFitBufferTextures(texels, why))
  {
    if (!this->WarnedBadInput)
    {
      vtkWarningWithObjectMacro(
        this->Owner, << "Input cannot be tessellated (" << why << "): drawing the base mesh.");
      this->WarnedBadInput = true;
    }
    return false;
  }
  ++this->TableUploads;
  UploadBufferTexture(this->FaceBuffer, this->FaceTexture, renWin, texels.Faces);
  UploadBufferTexture(this->FaceBoneBuffer, this->FaceBoneTexture, renWin, texels.FaceBones);
  UploadBufferTexture(this->BoneBuffer, this->BoneTexture, renWin, texels.Bones);
  tables = std::move(summary);
  this->LevelDataTime = vtkTimeStamp(); // levels may have changed with the input
  this->PoseArray = nullptr;            // poses are checked against the new bone table
  this->Poses.ForgetPartial();
  this->TreeDataValid = true;
  return true;
}

//------------------------------------------------------------------------------
void TreeGPUTables::UpdateLevelData(vtkOpenGLRenderWindow* renWin,
  const refine::Parameters& parameters,
  vtkMTimeType ownerMTime,
  const TreeTableSummary& tables)
{
  if (this->LevelTexture && this->LevelDataTime > ownerMTime &&
    this->LevelDataTime > this->TreeDataTime)
  {
    return;
  }
  const int numLevels = tables.NumberOfLevels;
  std::vector<double> cullDistances(static_cast<std::size_t>(numLevels));
  std::vector<double> weights(static_cast<std::size_t>(numLevels));
  for (int l = 0; l < numLevels; ++l)
  {
    cullDistances[static_cast<std::size_t>(l)] = parameters.GetLevelCullDistance(l);
    weights[static_cast<std::size_t>(l)] = parameters.LevelWeight(l);
  }
  const std::vector<float> levels = PackLevelTable(cullDistances, weights, tables.ModelScale);
  UploadBufferTexture(this->LevelBuffer, this->LevelTexture, renWin, levels);
  this->LevelDataTime.Modified();
}

void TreeGPUTables::UpdateDisplacementTexture(vtkOpenGLRenderWindow* renWin, vtkImageData* image)
{
  const bool builtIn = image == nullptr;
  if (this->DisplacementTexture && builtIn == this->DisplacementIsBuiltIn &&
    (builtIn || this->DisplacementTime > image->GetMTime()))
  {
    return;
  }
  refine::DisplacementMap map;
  std::string error;
  if (!builtIn && !DisplacementMapFromImage(image, map, error))
  {
    vtkErrorWithObjectMacro(this->Owner, << error << "; using the built-in bark map.");
  }
  if (map.Values.empty())
  {
    // the bark map is shared with the CPU refinement (vtkTreeRefinement)
    map.Width = map.Height = 256;
    map.Values = refine::BuildBarkMap(map.Width);
  }
  if (!this->DisplacementTexture)
  {
    this->DisplacementTexture = vtkSmartPointer<vtkTextureObject>::New();
  }
  // The evaluation stage band-limits the map with textureLod: the mipmap levels are the
  // CPU refinement's own (refine::BuildMipLevels), not the driver's, so both sample alike.
  refine::BuildMipLevels(map);
  vtkTextureObject* texture = this->DisplacementTexture;
  texture->SetContext(renWin);
  texture->SetWrapS(vtkTextureObject::Repeat);
  texture->SetWrapT(vtkTextureObject::Repeat);
  texture->SetMinificationFilter(vtkTextureObject::LinearMipmapLinear);
  texture->SetMagnificationFilter(vtkTextureObject::Linear);
  texture->SetGenerateMipmap(false);
  texture->SetBaseLevel(0);
  texture->SetMaxLevel(static_cast<int>(map.Mips.size()));
  texture->Create2DFromRaw(static_cast<unsigned int>(map.Width),
    static_cast<unsigned int>(map.Height),
    1,
    VTK_FLOAT,
    map.Values.data());
  texture->Activate();
  const GLint internalFormat = static_cast<GLint>(texture->GetInternalFormat(VTK_FLOAT, 1, false));
  const GLenum format = texture->GetFormat(VTK_FLOAT, 1, false);
  for (std::size_t level = 0; level < map.Mips.size(); ++level)
  {
    const refine::DisplacementMap& mip = map.Mips[level];
    glTexImage2D(GL_TEXTURE_2D,
      static_cast<GLint>(level + 1),
      internalFormat,
      mip.Width,
      mip.Height,
      0,
      format,
      GL_FLOAT,
      mip.Values.data());
  }
  texture->Deactivate();
  this->DisplacementIsBuiltIn = builtIn;
  this->DisplacementTime.Modified();
}

bool TreeGPUTables::UpdatePoseData(vtkOpenGLRenderWindow* renWin,
  vtkDataArray* poses,
  const TreeTableSummary& tables)
{
  if (!poses)
  {
    return false;
  }
  if (this->Poses.GetTexture() && poses == this->PoseArray &&
    poses->GetMTime() == this->PoseArrayMTime)
  {
    return this->PoseValid;
  }
  this->PoseArray = poses;
  this->PoseArrayMTime = poses->GetMTime();
  this->PoseValid = this->Poses.Update(renWin, poses, tables.NumberOfBones, tables.ModelScale);
  if (!this->PoseValid)
  {
    // the full check only words the warning
    std::string error;
    ValidateBonePoses(poses, tables.NumberOfBones, error);
    if (!this->WarnedBadPoses)
    {
      vtkWarningWithObjectMacro(
        this->Owner, << "Bone poses ignored (" << error << "); drawing the rest pose.");
      this->WarnedBadPoses = true;
    }
  }
  return this->PoseValid;
}

//------------------------------------------------------------------------------
std::array<vtkTextureObject*, 5> TreeGPUTables::TableTextures() const
{
  return { this->FaceTexture.Get(),
    this->FaceBoneTexture.Get(),
    this->BoneTexture.Get(),
    this->LevelTexture.Get(),
    this->DisplacementTexture.Get() };
}

void TreeGPUTables::Activate(bool posed)
{
  if (posed)
  {
    this->Poses.GetTexture()->Activate();
  }
  for (vtkTextureObject* t : this->TableTextures())
  {
    t->Activate();
  }
}

void TreeGPUTables::Deactivate(bool posed)
{
  for (vtkTextureObject* t : this->TableTextures())
  {
    t->Deactivate();
  }
  if (posed)
  {
    this->Poses.GetTexture()->Deactivate();
  }
}

void TreeGPUTables::SetSamplers(vtkShaderProgram* program, bool posed) const
{
  program->SetUniformi("treeFaces", this->FaceTexture->GetTextureUnit());
  program->SetUniformi("treeFaceBones", this->FaceBoneTexture->GetTextureUnit());
  program->SetUniformi("treeBones", this->BoneTexture->GetTextureUnit());
  program->SetUniformi("treeLevels", this->LevelTexture->GetTextureUnit());
  program->SetUniformi("treeDisplacement", this->DisplacementTexture->GetTextureUnit());
  // Unposed, the sampler still needs a buffer texture's unit: two sampler types on
  // one unit make the draw invalid even where the shader never samples.
  program->SetUniformi("treeBonePoses",
    posed ? this->Poses.GetTexture()->GetTextureUnit() : this->BoneTexture->GetTextureUnit());
  program->SetUniformi("treePosed", posed ? 1 : 0);
}

void TreeGPUTables::ReleaseGraphicsResources(vtkWindow* win)
{
  for (auto* texture : { &this->FaceTexture,
         &this->FaceBoneTexture,
         &this->BoneTexture,
         &this->LevelTexture,
         &this->DisplacementTexture })
  {
    if (*texture)
    {
      (*texture)->ReleaseGraphicsResources(win);
      *texture = nullptr;
    }
  }
  for (auto* buffer :
    { &this->FaceBuffer, &this->FaceBoneBuffer, &this->BoneBuffer, &this->LevelBuffer })
  {
    if (*buffer)
    {
      (*buffer)->ReleaseGraphicsResources();
      *buffer = nullptr;
    }
  }
  this->Poses.ReleaseGraphicsResources(win);
  this->TreeDataInput = nullptr; // uploads again on the next render
  this->PoseArray = nullptr;
}
} // namespace treeremodel
