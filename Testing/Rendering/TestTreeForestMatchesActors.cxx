// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeForestMapper's instanced forest against the same trees drawn by one
// vtkTreeTessellationMapper each with the placement as actor matrix: the same pixels,
// the same primitives and the same bounds; one table upload per source tree against one
// per tree; and per-instance bone poses drawn where the same trees moved by placement are.
#include "TreeForestTestHelpers.h"

#include "vtkActor.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTesting.h"
#include "vtkTreeForestMapper.h"
#include "vtkTreeTessellationMapper.h"

#include "TreeRenderTiming.h" // the CLI's camera

#include <iostream>

int TestTreeForestMatchesActors(int argc, char* argv[])
{
  foresttest::NineTrees scene;
  if (!foresttest::MakeNineTrees(scene, argc, argv))
  {
    return EXIT_FAILURE;
  }
  foresttest::Checks expect;
  const double cull = scene.TwigCullDistance;

  foresttest::ForestView view(scene.Forest, 320, 240);
  vtkTreeForestMapper* forest = view.Mapper;
  vtkActor* forestActor = view.Actor;
  vtkRenderer* renderer = view.Renderer;
  vtkRenderWindow* window = view.Window;
  for (int level = 2; level < 6; ++level)
  {
    forest->SetLevelCullDistance(level, cull);
  }

  std::vector<vtkSmartPointer<vtkTreeTessellationMapper>> mappers;
  std::vector<vtkSmartPointer<vtkActor>> actors;
  for (const foresttest::Instance& in : scene.Instances)
  {
    auto mapper = vtkSmartPointer<vtkTreeTessellationMapper>::New();
    mapper->SetInputData(scene.Sources[static_cast<std::size_t>(in.Source)]);
    mapper->ScalarVisibilityOff();
    for (int level = 2; level < 6; ++level)
    {
      mapper->SetLevelCullDistance(level, cull);
    }
    auto actor = vtkSmartPointer<vtkActor>::New();
    actor->SetMapper(mapper);
    vtkNew<vtkMatrix4x4> m;
    m->DeepCopy(in.Matrix.data());
    actor->SetUserMatrix(m);
    foresttest::StyleBark(actor);
    actor->VisibilityOff();
    renderer->AddActor(actor);
    mappers.push_back(mapper);
    actors.push_back(actor);
  }
  treerender::PlaceCamera(renderer, scene.Centre, scene.CameraDistance);

  window->Render();
  const std::vector<unsigned char> instanced = foresttest::Capture(window);
  const vtkIdType forestPrimitives = forest->GetLastPrimitivesGenerated();
  expect(forest->GetLastDrawTessellated(), "the forest was tessellated");

  forestActor->VisibilityOff();
  for (auto& actor : actors)
  {
    actor->VisibilityOn();
  }
  window->Render();
  const std::vector<unsigned char> separate = foresttest::Capture(window);
  vtkIdType separatePrimitives = 0, separateUploads = 0;
  for (auto& mapper : mappers)
  {
    separatePrimitives += mapper->GetLastPrimitivesGenerated();
    separateUploads += mapper->GetNumberOfTableUploads();
  }
  const double difference = foresttest::PixelDifference(instanced, separate, 40);
  std::cout << "primitives: forest " << forestPrimitives << ", separate mappers "
            << separatePrimitives << "; table uploads: forest " << forest->GetNumberOfTableUploads()
            << ", separate " << separateUploads << "; pixels differing: " << 100.0 * difference
            << " % of " << instanced.size() / 3 << " (" << foresttest::Covered(instanced)
            << " covered)\n";
  expect(foresttest::Covered(instanced) > instanced.size() / 3 / 20, "the forest covers the view");
  expect(difference < 0.005, "the instanced image equals the separate mappers' image");
  expect(std::llabs(forestPrimitives - separatePrimitives) <= separatePrimitives / 200,
    "the same primitives as the separate mappers");
  expect(forest->GetNumberOfTableUploads() == 3 && separateUploads == 9,
    "3 table uploads for the forest, 9 for the separate mappers");

  // bounds: the instance's own through its placement, as the actor's
  for (std::size_t i = 0; i < actors.size(); ++i)
  {
    double fb[6];
    double* ab = actors[i]->GetBounds();
    if (!expect(forest->GetInstanceBounds(static_cast<vtkIdType>(i), fb), "instance bounds"))
    {
      continue;
    }
    for (int c = 0; c < 6; ++c)
    {
      expect(std::fabs(fb[c] - ab[c]) <= 1e-9 * scene.Size,
        "instance " + std::to_string(i) + " bounds match its placement");
    }
  }

  // Per-instance poses: every bone of instance i moved by t_i draws the tree moved by
  // its placement times a translation by t_i.
  std::vector<foresttest::Instance> posed = scene.Instances, moved = scene.Instances;
  for (std::size_t i = 0; i < posed.size(); ++i)
  {
    const double t[3] = { 0.03 * scene.Size * static_cast<double>(i % 3),
      0.05 * scene.Size * static_cast<double>(i % 2),
      -0.02 * scene.Size * static_cast<double>(i) };
    posed[i].Poses =
      foresttest::TranslationPoses(scene.Sources[static_cast<std::size_t>(posed[i].Source)], t);
    vtkNew<vtkMatrix4x4> m, shift, product;
    m->DeepCopy(scene.Instances[i].Matrix.data());
    for (int r = 0; r < 3; ++r)
    {
      shift->SetElement(r, 3, t[r]);
    }
    vtkMatrix4x4::Multiply4x4(m, shift, product);
    for (int e = 0; e < 16; ++e)
    {
      moved[i].Matrix[static_cast<std::size_t>(e)] = product->GetElement(e / 4, e % 4);
    }
  }
  for (auto& actor : actors)
  {
    actor->VisibilityOff();
  }
  forestActor->VisibilityOn();
  const vtkIdType posesBefore = forest->GetNumberOfPoseUploads();
  forest->SetInputDataObject(foresttest::MakeForest(scene.Sources, posed));
  window->Render();
  const std::vector<unsigned char> posedImage = foresttest::Capture(window);
  expect(forest->GetNumberOfPoseUploads() == posesBefore + 3, "one pose upload per source tree");
  for (int s = 0; s < forest->GetNumberOfSourceTrees(); ++s)
  {
    expect(forest->GetLastSourcePoseArrays(s) == 3, "3 pose arrays per source tree");
  }
  expect(forest->GetNumberOfTableUploads() == 3, "new instances of the same sources: no uploads");
  forest->SetInputDataObject(foresttest::MakeForest(scene.Sources, moved));
  window->Render();
  const std::vector<unsigned char> movedImage = foresttest::Capture(window);
  const double poseDifference = foresttest::PixelDifference(posedImage, movedImage, 40);
  std::cout << "posed against moved: " << 100.0 * poseDifference << " % of pixels differ; "
            << "posed against unposed: "
            << 100.0 * foresttest::PixelDifference(posedImage, instanced, 40) << " %\n";
  expect(poseDifference < 0.005, "per-instance poses draw where the moved trees are");
  expect(foresttest::PixelDifference(posedImage, instanced, 40) > 0.01, "the poses move the trees");

  // One pose array shared by every instance of a source: uploaded once for all of them.
  std::vector<foresttest::Instance> shared = posed;
  for (auto& in : shared)
  {
    for (const auto& p : posed)
    {
      if (p.Source == in.Source)
      {
        in.Poses = p.Poses; // the first posed instance of the same source
        break;
      }
    }
  }
  forest->SetInputDataObject(foresttest::MakeForest(scene.Sources, shared));
  window->Render();
  for (int s = 0; s < forest->GetNumberOfSourceTrees(); ++s)
  {
    expect(forest->GetLastSourcePoseArrays(s) == 1, "a shared pose array is uploaded once");
  }
  const vtkIdType uploads = forest->GetNumberOfPoseUploads();
  window->Render();
  expect(forest->GetNumberOfPoseUploads() == uploads, "unchanged poses are not uploaded again");
  shared[0].Poses->Modified();
  window->Render();
  expect(forest->GetNumberOfPoseUploads() == uploads + 1, "changed poses are uploaded again");

  // Tessellation off: each instance's base mesh through the standard path, with the
  // actor's matrix times its placement, as the separate mappers draw theirs.
  forest->SetInputDataObject(scene.Forest);
  forest->TessellationOff();
  window->Render();
  const std::vector<unsigned char> baseForest = foresttest::Capture(window);
  vtkIdType baseTriangles = 0;
  for (const foresttest::Instance& in : scene.Instances)
  {
    baseTriangles += scene.Sources[static_cast<std::size_t>(in.Source)]->GetNumberOfCells();
  }
  expect(!forest->GetLastDrawTessellated(), "tessellation off: the standard path");
  expect(forest->GetLastPrimitivesGenerated() == baseTriangles,
    "tessellation off: every instance's base triangles, got " +
      std::to_string(forest->GetLastPrimitivesGenerated()) + " of " +
      std::to_string(baseTriangles));
  forestActor->VisibilityOff();
  for (std::size_t i = 0; i < actors.size(); ++i)
  {
    mappers[i]->TessellationOff();
    actors[i]->VisibilityOn();
  }
  window->Render();
  const double baseDifference =
    foresttest::PixelDifference(baseForest, foresttest::Capture(window), 40);
  std::cout << "base meshes: " << 100.0 * baseDifference << " % of pixels differ\n";
  expect(baseDifference < 0.005, "the base meshes are placed as the separate mappers' are");
  return expect.Ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
