// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeLeafMapper's level of detail on the sample tree's leaves (drawn alone):
// - thinning: from near to far the drawn count falls monotonically and the total card area
//   (the sum of squared card scales) stays within 10 % of all the leaves'; on screen the
//   thinned leaves cover 0.7-1.6 times the pixels all of them cover unthinned (fewer cards
//   overlap less: 1.0-1.5 measured);
// - the vertex stage scales each card as treeremodel::LeafCardScale does: the GPU's image
//   matches the same cards scaled on the CPU and drawn by vtkPolyDataMapper, and differs
//   from the unthinned one;
// - culling: with the bark's cull distances the leaves of culled twigs go (the count the
//   mapper reports is the one computed here from the attach points and bone levels).
#include "TreeLeafTestHelpers.h"

#include "LeafAttachment.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkFieldData.h"
#include "vtkPoints.h"

#include <map>
#include <set>

namespace
{
double Distance(const double a[3], const double b[3])
{
  return std::sqrt(
    (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

/// The leaves with every card scaled about its attach point as the mapper should, for an
/// eye at `eye`.
vtkSmartPointer<vtkPolyData> ScaledOnCPU(vtkPolyData* leaves,
  const double eye[3],
  const treeremodel::LeafThinningOptions& options)
{
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->DeepCopy(leaves);
  vtkDataArray* ids = leaves->GetCellData()->GetArray("LeafId");
  vtkDataArray* attach = leaves->GetCellData()->GetArray("LeafAttachPoint");
  vtkPoints* points = out->GetPoints();
  for (vtkIdType c = 0; c < leaves->GetNumberOfCells(); ++c)
  {
    double a[3];
    attach->GetTuple(c, a);
    const double scale = treeremodel::LeafCardScale(
      treeremodel::LeafRank(static_cast<long long>(ids->GetComponent(c, 0))),
      Distance(a, eye),
      options);
    vtkIdType n = 0;
    const vtkIdType* pts = nullptr;
    leaves->GetPolys()->GetCellAtId(c, n, pts);
    for (vtkIdType k = 0; k < n; ++k)
    {
      double p[3];
      leaves->GetPoint(pts[k], p);
      points->SetPoint(pts[k],
        a[0] + scale * (p[0] - a[0]),
        a[1] + scale * (p[1] - a[1]),
        a[2] + scale * (p[2] - a[2]));
    }
  }
  return out;
}
} // namespace

int TestTreeLeafLOD(int argc, char* argv[])
{
  treetest::LeafScene scene;
  if (!treetest::StartLeafScene(scene, argc, argv))
  {
    return EXIT_FAILURE;
  }
  treetest::Scene& tree = scene.Tree;
  tree.Actor->VisibilityOff(); // the leaves alone
  tree.Window->SetSize(300, 375);
  vtkTreeLeafMapper* mapper = scene.Layer->LeafMapper();
  mapper->RemoveAllLevelCullDistances();
  const double h = tree.Height;
  mapper->SetThinningStartDistance(0.5 * h);
  const long long all = treerender::LeafCount(scene.Leaves);
  int failures = 0;

  // Thinning: count, area and covered pixels from near to far.
  vtkIdType previous = all + 1;
  for (const double d : { 0.4, 0.6, 0.8, 1.0, 1.3, 1.7, 2.2, 3.0 })
  {
    treetest::PlaceCamera(tree, tree.Centre, d * h);
    mapper->SetThinningStartDistance(0.0);
    tree.Window->Render();
    const std::size_t fullPixels = treetest::Count(treetest::GreenMask(tree.Window));
    mapper->SetThinningStartDistance(0.5 * h);
    tree.Window->Render();
    const std::size_t thinnedPixels = treetest::Count(treetest::GreenMask(tree.Window));
    const vtkIdType drawn = mapper->GetLastDrawnLeafCount();
    const double area = mapper->GetLastDrawnCardArea();
    const double coverage = fullPixels ? static_cast<double>(thinnedPixels) / fullPixels : 0.0;
    std::cout << d << " diagonals: " << drawn << " of " << all << " leaves, card area " << area
              << ", leaf pixels " << thinnedPixels << " thinned / " << fullPixels << " all ("
              << coverage << ")\n";
    if (drawn > previous || std::fabs(area / all - 1.0) > 0.1 || coverage < 0.7 || coverage > 1.6)
    {
      std::cerr << "thinning at " << d << " diagonals: count must not rise, area and coverage "
                << "must stay those of all the leaves\n";
      ++failures;
    }
    previous = drawn;
  }
  if (previous > all / 2)
  {
    std::cerr << "far away, " << previous << " of " << all << " leaves are still drawn\n";
    ++failures;
  }

  // The GPU's cards against the CPU's.
  treetest::PlaceCamera(tree, tree.Centre, 1.3 * h);
  vtkCamera* camera = tree.Renderer->GetActiveCamera();
  double range[2];
  camera->GetClippingRange(range);
  tree.Window->Render();
  const treetest::DepthImage fromGPU = treetest::GrabDepth(tree.Window);
  treeremodel::LeafThinningOptions options;
  options.StartDistance = mapper->GetThinningStartDistance();
  options.Exponent = mapper->GetThinningExponent();
  options.MinimumFraction = mapper->GetThinningMinimumFraction();
  options.FadeWidth = mapper->GetThinningFadeWidth();
  treerender::LeafLayer cpu;
  cpu.Setup(ScaledOnCPU(scene.Leaves, camera->GetPosition(), options), false, 0.0, false);
  scene.Layer->Actor->VisibilityOff();
  tree.Renderer->AddActor(cpu.Actor);
  tree.Window->Render();
  camera->SetClippingRange(range);
  tree.Window->Render();
  const treetest::DepthImage fromCPU = treetest::GrabDepth(tree.Window);
  cpu.Actor->VisibilityOff();
  scene.Layer->Actor->VisibilityOn();
  mapper->SetThinningStartDistance(0.0);
  tree.Window->Render();
  camera->SetClippingRange(range);
  tree.Window->Render();
  const treetest::DepthImage unthinned = treetest::GrabDepth(tree.Window);
  const treetest::Difference same = treetest::CompareDepth(fromGPU, fromCPU, range, 0.002 * h);
  const treetest::Difference thinned = treetest::CompareDepth(fromGPU, unthinned, range, 0.002 * h);
  std::cout << "GPU vs CPU cards: silhouette " << same.Silhouette << ", depth " << same.Depth
            << "; thinned vs all: silhouette " << thinned.Silhouette << "\n";
  if (same.Silhouette > 0.01 || same.Depth > 0.01 || thinned.Silhouette < 0.1)
  {
    std::cerr << "the mapper's cards are not those of treeremodel::LeafCardScale\n";
    ++failures;
  }

  // Culling with the bark: level 3 (the twigs) beyond 0.9 diagonals.
  tree.Mapper->RemoveAllLevelCullDistances();
  tree.Mapper->SetLevelCullDistance(3, 0.9 * h);
  mapper->CopyLevelCullDistances(tree.Mapper);
  treetest::PlaceCamera(tree, tree.Centre, 0.8 * h);
  tree.Window->Render();
  vtkDataArray* ids = scene.Leaves->GetCellData()->GetArray("LeafId");
  vtkDataArray* attach = scene.Leaves->GetCellData()->GetArray("LeafAttachPoint");
  vtkDataArray* bone = scene.Leaves->GetCellData()->GetArray("LeafBone");
  vtkDataArray* level = scene.Leaves->GetFieldData()->GetArray("BoneLevel");
  std::set<long long> kept, seen;
  for (vtkIdType c = 0; c < scene.Leaves->GetNumberOfCells(); ++c)
  {
    double a[3];
    attach->GetTuple(c, a);
    const long long id = static_cast<long long>(ids->GetComponent(c, 0));
    seen.insert(id);
    const int l =
      static_cast<int>(level->GetComponent(static_cast<vtkIdType>(bone->GetComponent(c, 0)), 0));
    if (l != 3 || Distance(a, camera->GetPosition()) <= 0.9 * h)
    {
      kept.insert(id);
    }
  }
  std::cout << "culled with level 3 beyond 0.9 diagonals: " << mapper->GetLastDrawnLeafCount()
            << " drawn, " << kept.size() << " expected of " << seen.size() << "\n";
  if (mapper->GetLastDrawnLeafCount() != static_cast<vtkIdType>(kept.size()) ||
    kept.size() == seen.size() || kept.empty())
  {
    std::cerr << "the leaves of culled twigs must go with them\n";
    ++failures;
  }
  return failures == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}
