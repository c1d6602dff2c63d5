// SPDX-License-Identifier: BSD-3-Clause
// A hostile remodelled tree (issue 14; the corruptions of Testing/Cxx/TreeCorruptions.h)
// given to vtkTreeTessellationMapper: it renders without crashing, draws nothing, reports
// the error once and has uninitialised bounds, whether the renderer culls the empty actor
// or asks it to draw. A corruption of an array the mapper does not read leaves it drawing,
// and the valid tree afterwards is tessellated again. A plain mesh (no tables) with a bad
// point id is refused too: the standard path would read it.
#include "TreeFaceBones.h"
#include "TreeTessellationTestHelpers.h"

#include "../Cxx/TreeCorruptions.h"

#include "vtkCommand.h"
#include "vtkCullerCollection.h"
#include "vtkMath.h"
#include "vtkPointData.h"

#include <iostream>
#include <string>

namespace
{
class Messages : public vtkCommand
{
public:
  static Messages* New() { return new Messages; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    std::string& to = event == vtkCommand::ErrorEvent ? this->Errors : this->Warnings;
    to += data ? static_cast<const char*>(data) : "";
    to += "\n";
    this->ErrorCount += event == vtkCommand::ErrorEvent ? 1 : 0;
  }
  void Clear()
  {
    this->Errors.clear();
    this->Warnings.clear();
    this->ErrorCount = 0;
  }
  std::string Errors, Warnings;
  int ErrorCount = 0;
};
}

int TestTreeTessellationInvalidInput(int argc, char* argv[])
{
  treetest::Scene scene;
  if (!treetest::StartScene(scene, argc, argv, 120, 150))
  {
    return EXIT_FAILURE;
  }
  treetest::PlaceCamera(scene, scene.Centre, 0.5 * scene.Height);
  vtkNew<Messages> messages;
  scene.Mapper->AddObserver(vtkCommand::ErrorEvent, messages);
  scene.Mapper->AddObserver(vtkCommand::WarningEvent, messages);
  vtkNew<vtkPolyData> tree;
  tree->DeepCopy(scene.Remodeler->GetOutput());
  // stored per-face bone lists (a file written with StoreFaceBones): the corruptions break them
  treeremodel::AddFaceBones(tree, treeremodel::DeriveFaceBones(tree));
  int failures = 0;
  auto fail = [&failures](const std::string& what, const std::string& why)
  {
    std::cerr << what << ": " << why << "\n";
    ++failures;
  };
  auto drawsTheTree = [&](const std::string& what)
  {
    scene.Mapper->SetInputData(tree);
    messages->Clear();
    scene.Window->Render();
    if (!scene.Mapper->GetLastDrawTessellated() || scene.Mapper->GetLastPrimitivesGenerated() <= 0)
    {
      fail(what, "the valid tree was not tessellated");
    }
    if (messages->ErrorCount != 0)
    {
      fail(what, "errors on the valid tree: " + messages->Errors);
    }
  };
  drawsTheTree("before");
  const vtkIdType valid = scene.Mapper->GetLastPrimitivesGenerated();
  std::cout << "valid tree: " << valid << " primitives\n";

  // The remodeler's own output stores no per-face lists: the mapper derives them, draws the
  // same, and refuses a bad bone id they would be derived from.
  vtkPolyData* derived = scene.Remodeler->GetOutput();
  scene.Mapper->SetInputData(derived);
  messages->Clear();
  scene.Window->Render();
  if (treeremodel::HasStoredFaceBones(derived) ||
    scene.Mapper->GetLastPrimitivesGenerated() != valid || messages->ErrorCount != 0)
  {
    fail("derived lists",
      std::to_string(scene.Mapper->GetLastPrimitivesGenerated()) + " primitives, not " +
        std::to_string(valid) + ": " + messages->Errors);
  }
  vtkNew<vtkPolyData> badIds;
  badIds->DeepCopy(derived);
  const vtkIdType bones = treecorrupt::NumberOfBones(derived);
  badIds->GetPointData()->GetArray("BoneIds")->SetComponent(3, 0, static_cast<double>(bones));
  scene.Mapper->SetInputData(badIds);
  messages->Clear();
  scene.Window->Render();
  if (scene.Mapper->GetLastPrimitivesGenerated() != 0 || messages->ErrorCount != 1 ||
    messages->Errors.find("BoneIds of point 3 names bone " + std::to_string(bones)) ==
      std::string::npos)
  {
    fail("derived lists, a bad bone id", messages->Errors);
  }

  for (const bool culled : { true, false })
  {
    // Without cullers the renderer asks the actor to draw whatever its bounds.
    if (!culled)
    {
      scene.Renderer->GetCullers()->RemoveAllItems();
    }
    for (const treecorrupt::Corruption& c : treecorrupt::Corruptions(tree))
    {
      const std::string what = c.Name + (culled ? " (culled)" : " (drawn)");
      vtkSmartPointer<vtkPolyData> bad = treecorrupt::Corrupted(tree, c);
      scene.Mapper->SetInputData(bad);
      messages->Clear();
      scene.Window->Render();
      scene.Window->Render(); // reported once per input change, not once per frame
      const vtkIdType primitives = scene.Mapper->GetLastPrimitivesGenerated();
      std::cout << what << ": " << primitives << " primitives, "
                << (messages->Errors.empty() ? messages->Warnings : messages->Errors);
      if (c.ReadBy & treecorrupt::Mapper)
      {
        if (primitives != 0 || scene.Mapper->GetLastDrawTessellated())
        {
          fail(what, "drawn (" + std::to_string(primitives) + " primitives)");
        }
        if (messages->ErrorCount != 1 ||
          messages->Errors.find("Invalid input, not drawn: " + c.Expected) == std::string::npos)
        {
          fail(what,
            "expected one error naming '" + c.Expected + "', got " +
              std::to_string(messages->ErrorCount) + ": " + messages->Errors);
        }
        if (vtkMath::AreBoundsInitialized(scene.Mapper->GetBounds()))
        {
          fail(what, "the bounds are initialised");
        }
      }
      else if (messages->ErrorCount != 0 || primitives <= 0)
      {
        // an array the mapper does not read (a bad pose: a warning, the rest pose)
        fail(what, "not drawn as usual: " + messages->Errors);
      }
    }
  }
  drawsTheTree("after");
  if (scene.Mapper->GetLastPrimitivesGenerated() != valid)
  {
    fail("after",
      "the valid tree draws " + std::to_string(scene.Mapper->GetLastPrimitivesGenerated()) +
        " primitives, not " + std::to_string(valid));
  }

  // A plain mesh (no tables, the standard path) with a point id past the points.
  vtkNew<vtkPolyData> plain;
  plain->SetPoints(tree->GetPoints());
  vtkNew<vtkCellArray> polys;
  polys->DeepCopy(tree->GetPolys());
  plain->SetPolys(polys);
  treecorrupt::SetConnectivity(plain, 4, plain->GetNumberOfPoints());
  scene.Mapper->SetInputData(plain);
  messages->Clear();
  scene.Window->Render();
  if (scene.Mapper->GetLastPrimitivesGenerated() != 0 ||
    messages->Errors.find("triangle 1 refers to point") == std::string::npos)
  {
    fail("plain mesh", "drawn or not reported: " + messages->Errors);
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
