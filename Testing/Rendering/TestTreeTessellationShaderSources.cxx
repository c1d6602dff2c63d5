// SPDX-License-Identifier: BSD-3-Clause
// The program vtkTreeTessellationMapper compiles from VTK 9.1's own fragment stage
// (TreeTessellationShaders.h, issue 15): every stage at GLSL 4.00, the table layout in the
// control and evaluation stages, none of the tags that the mapper (in place of
// vtkOpenGLShaderCache) must replace, and cell colours read through the patch id. It reads
// the program through TreeTessellationProgram.h, whichever way the VTK in use compiles it.
#include "TreeTessellationTestHelpers.h"

#include "vtkCallbackCommand.h"
#include "vtkCommand.h"
#include "vtkShader.h"

#include "TreeTableLayout.h"
#include "TreeTessellationProgram.h"

#include <iostream>
#include <string>

namespace
{
struct Captured
{
  bool Tessellation = false;
  std::string Vertex, TessControl, TessEvaluation, Fragment;
};

void Capture(vtkObject*, unsigned long, void* clientData, void* callData)
{
  auto* captured = static_cast<Captured*>(clientData);
  auto* program = static_cast<vtkShaderProgram*>(callData);
  captured->Tessellation = treeremodel::IsTessellationProgram(program);
  if (!captured->Tessellation)
  {
    return;
  }
  const treeremodel::TessellationSources sources = treeremodel::TessellationSourcesOf(program);
  captured->Vertex = sources.Vertex;
  captured->Fragment = sources.Fragment;
  captured->TessControl = sources.TessControl;
  captured->TessEvaluation = sources.TessEvaluation;
}

int CheckSources(const Captured& c, const char* what)
{
  int failures = 0;
  auto fail = [&](const std::string& why)
  {
    std::cerr << what << ": " << why << "\n";
    ++failures;
  };
  if (!c.Tessellation)
  {
    fail("the draw's program is not the tessellation program");
    return failures;
  }
  const std::string layout = treeremodel::tables::TableLayoutGLSLDefines();
  const std::pair<const char*, const std::string*> stages[] = { { "vertex", &c.Vertex },
    { "control", &c.TessControl },
    { "evaluation", &c.TessEvaluation },
    { "fragment", &c.Fragment } };
  for (const auto& stage : stages)
  {
    const std::string& s = *stage.second;
    if (s.compare(0, 18, "#version 400 core\n") != 0 || s.find("#version", 1) != std::string::npos)
    {
      fail(std::string("the ") + stage.first + " stage does not start with one #version 400 core");
    }
    for (const char* tag :
      { "//VTK::System::Dec", "//VTK::Output::Dec", "//TREE::", "gl_FragData" })
    {
      if (s.find(tag) != std::string::npos)
      {
        fail(std::string("the ") + stage.first + " stage still holds " + tag);
      }
    }
  }
  for (const std::string* s : { &c.TessControl, &c.TessEvaluation })
  {
    if (layout.empty() || s->find(layout) == std::string::npos)
    {
      fail("a tessellation stage lacks the table layout's #defines");
    }
  }
  if (c.Fragment.find("out vec4 fragOutput0;") == std::string::npos)
  {
    fail("the fragment stage declares no fragOutput0");
  }
  if (c.TessEvaluation.find("out vec3 normalVCVSOutput;") == std::string::npos ||
    c.Fragment.find("in vec3 normalVCVSOutput;") == std::string::npos)
  {
    fail("the lit fragment stage is not fed the refined normal");
  }
  return failures;
}
}

int TestTreeTessellationShaderSources(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 120, 150))
  {
    return EXIT_FAILURE;
  }
  Captured captured;
  vtkNew<vtkCallbackCommand> observer;
  observer->SetCallback(Capture);
  observer->SetClientData(&captured);
  scene.Mapper->AddObserver(vtkCommand::UpdateShaderEvent, observer);
  treetest::PlaceCamera(scene, scene.Centre, scene.Height);
  scene.Window->Render();
  int failures = 0;
  if (!scene.Mapper->GetLastDrawTessellated())
  {
    std::cerr << "the plain draw did not tessellate\n";
    ++failures;
  }
  failures += CheckSources(captured, "plain");
  if (captured.Fragment.find("treePrimitiveId") != std::string::npos)
  {
    std::cerr << "plain: the fragment stage reads the patch id without cell colours\n";
    ++failures;
  }

  // cell colours: VTK's fragment stage indexes them by gl_PrimitiveID, the patch id here
  captured = Captured();
  scene.Mapper->SetScalarModeToUseCellFieldData();
  scene.Mapper->SelectColorArray("Level");
  scene.Mapper->SetScalarRange(0, 3);
  scene.Mapper->ScalarVisibilityOn();
  scene.Window->Render();
  if (!scene.Mapper->GetLastDrawTessellated())
  {
    std::cerr << "the cell-coloured draw did not tessellate\n";
    ++failures;
  }
  failures += CheckSources(captured, "cell colours");
  if (captured.Fragment.find("gl_PrimitiveID") != std::string::npos ||
    captured.Fragment.find("flat in int treePrimitiveId;") == std::string::npos ||
    captured.TessEvaluation.find("treePrimitiveId = treePrimitiveBase + gl_PrimitiveID;") ==
      std::string::npos)
  {
    std::cerr << "cell colours: the fragment stage does not read the patch id\n";
    ++failures;
  }
  std::cout << failures << " failures\n";
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
