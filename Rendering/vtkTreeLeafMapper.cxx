// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeLeafMapper.h"

#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLBufferObject.h"
#include "vtkOpenGLHelper.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLVertexBufferObject.h"
#include "vtkPolyData.h"
#include "vtkRenderer.h"
#include "vtkShader.h"
#include "vtkShaderProgram.h"
#include "vtkTextureObject.h"

#include "TreeDataValidation.h"

#include <string>
#include <vector>

vtkStandardNewMacro(vtkTreeLeafMapper);

namespace
{
// Declarations before main(); the skin at the start of main(). The pose of bone b is the
// rows of [R | t] in texels 3b .. 3b + 2 (vtkTreeTessellationMapper's layout, unscaled).
const char* SkinDeclarations = R"(
uniform samplerBuffer leafPoses;
uniform int leafPosed;
in vec4 leafBoneIds;
in vec4 leafBoneWeights;
vec3 leafApply(int b, vec3 p)
{
  vec4 p4 = vec4(p, 1.0);
  return vec3(dot(texelFetch(leafPoses, 3 * b), p4), dot(texelFetch(leafPoses, 3 * b + 1), p4),
    dot(texelFetch(leafPoses, 3 * b + 2), p4));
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
  vec4 leafSkinnedMC = vertexMC;
  NORMAL_REST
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
        int b = int(leafBoneIds[k] + 0.5);
        p += w * leafApply(b, vertexMC.xyz / vertexMC.w);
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
)";
  auto put = [&](const std::string& tag, const std::string& text)
  { code.replace(code.find(tag), tag.size(), text); };
  put("NORMAL_REST", normals ? "vec3 leafSkinnedNormal = normalMC;" : "");
  put("NORMAL_SKIN", normals ? "n += w * leafTurn(b, normalMC);" : "");
  put(
    "NORMAL_SET", normals ? "leafSkinnedNormal = length(n) > 0.0 ? normalize(n) : normalMC;" : "");
  return code;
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
{
  // The poses act on model coordinates: the vertex buffer must stay in that frame.
  this->SetVBOShiftScaleMethod(vtkOpenGLVertexBufferObject::DISABLE_SHIFT_SCALE);
  this->MapDataArrayToVertexAttribute(
    "leafBoneIds", "BoneIds", vtkDataObject::FIELD_ASSOCIATION_POINTS, -1);
  this->MapDataArrayToVertexAttribute(
    "leafBoneWeights", "BoneWeights", vtkDataObject::FIELD_ASSOCIATION_POINTS, -1);
}

vtkTreeLeafMapper::~vtkTreeLeafMapper() = default;

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::UpdatePoses(vtkRenderer* ren)
{
  vtkPolyData* input = this->CurrentInput;
  vtkDataArray* poses = input ? input->GetFieldData()->GetArray("BonePose") : nullptr;
  if (this->PoseTexture && poses == this->PoseArray &&
    (!poses || poses->GetMTime() == this->PoseArrayMTime) && input &&
    input->GetMTime() == this->InputMTime)
  {
    return; // as last time
  }
  this->PoseArray = poses;
  this->PoseArrayMTime = poses ? poses->GetMTime() : 0;
  this->InputMTime = input ? input->GetMTime() : 0;
  this->Posed = false;
  std::vector<float> texels;
  if (poses)
  {
    std::string error;
    if (treeremodel::ValidateRemodelledTree(input,
          treeremodel::TreePoints | treeremodel::TreePointBones | treeremodel::TreeBonePose,
          error))
    {
      texels.resize(static_cast<std::size_t>(12 * poses->GetNumberOfTuples()));
      double m[16];
      for (vtkIdType b = 0; b < poses->GetNumberOfTuples(); ++b)
      {
        poses->GetTuple(b, m);
        for (int i = 0; i < 12; ++i)
        {
          texels[static_cast<std::size_t>(12 * b + i)] = static_cast<float>(m[i]);
        }
      }
      this->Posed = !texels.empty();
    }
    else if (!this->Warned)
    {
      vtkWarningMacro(<< "Leaves drawn in the rest pose: " << error << ".");
      this->Warned = true;
    }
  }
  if (texels.empty())
  {
    // A sampler needs a texture: one identity pose, unused (leafPosed is 0).
    texels = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 };
  }
  auto* renWin = static_cast<vtkOpenGLRenderWindow*>(ren->GetRenderWindow());
  if (!this->PoseBuffer)
  {
    this->PoseBuffer = vtkSmartPointer<vtkOpenGLBufferObject>::New();
    this->PoseBuffer->SetType(vtkOpenGLBufferObject::TextureBuffer);
  }
  if (!this->PoseTexture)
  {
    this->PoseTexture = vtkSmartPointer<vtkTextureObject>::New();
  }
  this->PoseTexture->SetContext(renWin);
  this->PoseBuffer->Upload(texels, vtkOpenGLBufferObject::TextureBuffer);
  this->PoseTexture->CreateTextureBuffer(
    static_cast<unsigned int>(texels.size() / 4), 4, VTK_FLOAT, this->PoseBuffer);
}

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::RenderPieceStart(vtkRenderer* ren, vtkActor* act)
{
  this->Superclass::RenderPieceStart(ren, act);
  this->UpdatePoses(ren);
  this->PoseTexture->Activate();
  this->LastDrawPosed = this->Posed;
}

void vtkTreeLeafMapper::RenderPieceFinish(vtkRenderer* ren, vtkActor* act)
{
  if (this->PoseTexture)
  {
    this->PoseTexture->Deactivate();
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
  source.insert(main, SkinDeclarations);
  vertex->SetSource(source);
}

void vtkTreeLeafMapper::SetMapperShaderParameters(vtkOpenGLHelper& cellBO,
  vtkRenderer* ren,
  vtkActor* act)
{
  this->Superclass::SetMapperShaderParameters(cellBO, ren, act);
  vtkShaderProgram* program = cellBO.Program;
  if (program && this->PoseTexture && program->IsUniformUsed("leafPoses"))
  {
    program->SetUniformi("leafPoses", this->PoseTexture->GetTextureUnit());
    program->SetUniformi("leafPosed", this->Posed ? 1 : 0);
  }
}

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::ReleaseGraphicsResources(vtkWindow* window)
{
  if (this->PoseTexture)
  {
    this->PoseTexture->ReleaseGraphicsResources(window);
    this->PoseTexture = nullptr;
  }
  if (this->PoseBuffer)
  {
    this->PoseBuffer->ReleaseGraphicsResources();
    this->PoseBuffer = nullptr;
  }
  this->PoseArray = nullptr;
  this->Superclass::ReleaseGraphicsResources(window);
}

//------------------------------------------------------------------------------
void vtkTreeLeafMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LastDrawPosed: " << this->LastDrawPosed << "\n";
}
