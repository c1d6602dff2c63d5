// SPDX-License-Identifier: BSD-3-Clause
#include "TreeTessellationShaders.h"

#include "vtkShaderProgram.h"

#include "TreeTableLayout.h"

#include "vtkTreeTessellationTCS.h"
#include "vtkTreeTessellationTES.h"
#include "vtkTreeTessellationVS.h"

#include <sstream>

namespace treeremodel
{
namespace
{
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
}

const char* TessellationGLSLVersion()
{
  return GLSLVersion;
}

bool AssembleTessellationSources(const std::string& vtkGeometry,
  const std::string& vtkFragment,
  const std::string& defines,
  TessellationSources& sources,
  std::string& why)
{
  if (!Trim(vtkGeometry).empty())
  {
    why = "VTK asked for a geometry stage, which the tessellated path does not have";
    return false;
  }
  // The fragment inputs: each must be one that the evaluation stage can produce.
  std::string fs = vtkFragment;
  std::string outDec, outImpl, unknown;
  if (!EvaluationOutputsFor(fs, outDec, outImpl, unknown))
  {
    why = "The fragment stage reads '" + unknown + "', which tessellation cannot provide";
    return false;
  }
  // Cell data (colours, picking ids) is indexed by the base face: the patch id.
  const bool primitiveId = vtkShaderProgram::Substitute(fs, "gl_PrimitiveID", "treePrimitiveId");
  if (primitiveId)
  {
    outDec += "flat out int treePrimitiveId;\n";
    outImpl += "  treePrimitiveId = treePrimitiveBase + gl_PrimitiveID;\n";
  }

  // What vtkOpenGLShaderCache would do for the version and outputs, at GLSL 4.00.
  sources.FragmentOutputs = DeclareFragmentOutputs(fs);
  const std::string header = std::string(GLSLVersion) + SystemDeclarations;
  // the table layout, for the stages that read the tables
  const std::string tableHeader = header + tables::TableLayoutGLSLDefines() + defines;
  vtkShaderProgram::Substitute(fs,
    "//VTK::System::Dec",
    header + "#define varying in\n" + (primitiveId ? "flat in int treePrimitiveId;\n" : ""));

  std::string vs = vtkTreeTessellationVS;
  std::string tcs = vtkTreeTessellationTCS;
  std::string tes = vtkTreeTessellationTES;
  vtkShaderProgram::Substitute(vs, "//VTK::System::Dec", header + defines);
  vtkShaderProgram::Substitute(tcs, "//VTK::System::Dec", tableHeader);
  vtkShaderProgram::Substitute(tes, "//VTK::System::Dec", tableHeader);
  vtkShaderProgram::Substitute(tes, "//TREE::Output::Dec", outDec);
  vtkShaderProgram::Substitute(tes, "//TREE::Output::Impl", outImpl);
  sources.Vertex = std::move(vs);
  sources.TessControl = std::move(tcs);
  sources.TessEvaluation = std::move(tes);
  sources.Fragment = std::move(fs);
  return true;
}

void ReplaceFragmentNormal(std::string& fragment)
{
  vtkShaderProgram::Substitute(fragment,
    "//VTK::Normal::Dec",
    "//VTK::Normal::Dec\n"
    "uniform mat3 normalMatrix;\n"
    "in vec3 normalVCVSOutput;");
  vtkShaderProgram::Substitute(fragment,
    "//VTK::Normal::Impl",
    "vec3 normalVCVSOutput = normalize(normalVCVSOutput);\n"
    "  if (gl_FrontFacing == false) { normalVCVSOutput = -normalVCVSOutput; }\n"
    "//VTK::Normal::Impl");
}
} // namespace treeremodel
