// SPDX-License-Identifier: BSD-3-Clause
// `treeremodel-bench surface`: the close-up quality of the refined surface (issue 20), on the
// CPU refinement (vtkTreeRefinement, which matches the GPU) of the sample tree and of
// generated trees, with and without the bark displacement.
#include "SurfaceQuality.h"

#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkXfrogReader.h"

#include "RefinementParameters.h"
#include "TreeGenerator.h"
#include "TreeRenderTiming.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <sys/stat.h>
#include <vector>

namespace
{

struct View
{
  const char* Name;
  double Diagonals;    // camera distance from the tree's centre, in bounding diagonals
  double LevelFalloff; // 1: every level refines as the trunk does
};

// The paper's near distance (Table 1's 13.5 at the bench's scale, 3.5 diagonals = 66.5) with
// the CLI's level of detail, and the camera inside the crown with every level refined alike.
const View Views[] = { { "near (0.71 d), falloff 0.6", 13.5 * 3.5 / 66.5, 0.6 },
  { "in the crown (0.3 d), falloff 1", 0.3, 1.0 } };

std::string GeneratedTree(const std::string& dir, std::size_t branches, int levels)
{
  const std::string path =
    dir + "/surface-tree-" + std::to_string(branches) + "-L" + std::to_string(levels) + ".obj";
  struct stat info
  {
  };
  if (stat(path.c_str(), &info) == 0 && info.st_size > 0)
  {
    return path;
  }
  auto options = treeremodel::OptionsForBranchCount(branches, levels);
  options.Seed = 2011;
  std::string error;
  if (!treeremodel::WriteXfrogObjFile(treeremodel::GenerateTree(options), options, path, error))
  {
    std::fprintf(stderr, "%s\n", error.c_str());
    return std::string();
  }
  return path;
}

std::string Num(double v)
{
  char text[32];
  std::snprintf(text, sizeof(text), "%g", v);
  return text;
}
}

int BenchSurface(const std::string& sampleTree, const std::string& dir, const std::string& variants)
{
  // RoundingLevel/DisplacementLevel[/ChildWeightExponent[/DisplacementBandLimit]]; "" for
  // 1/1 (as before issue 20; the rounding about the bone's line stays) and the defaults
  struct Variant
  {
    double Rounding, Displacement, ChildWeight, BandLimit;
    int Given; // how many of the four the variant names
  };
  const treeremodel::refine::Parameters defaults;
  std::vector<Variant> levels;
  for (std::size_t at = 0; at < variants.size();)
  {
    const std::size_t end = std::min(variants.find(',', at), variants.size());
    Variant v{ 0.0, 0.0, defaults.ChildWeightExponent, defaults.DisplacementBandLimit, 0 };
    v.Given = std::sscanf(variants.substr(at, end - at).c_str(),
      "%lf/%lf/%lf/%lf",
      &v.Rounding,
      &v.Displacement,
      &v.ChildWeight,
      &v.BandLimit);
    if (v.Given < 2)
    {
      std::fprintf(
        stderr, "--variants needs RL/DL, RL/DL/CW or RL/DL/CW/BL, e.g. 1/1,3/16,1/8/1,1/8/3/-16\n");
      return 2;
    }
    levels.push_back(v);
    at = end + 1;
  }
  if (levels.empty())
  {
    levels = { { 1.0, 1.0, defaults.ChildWeightExponent, defaults.DisplacementBandLimit, 2 },
      { defaults.RoundingLevel,
        defaults.DisplacementLevel,
        defaults.ChildWeightExponent,
        defaults.DisplacementBandLimit,
        2 } };
  }
  std::vector<std::string> trees{ sampleTree };
  for (const auto& [branches, levels] : { std::pair<std::size_t, int>{ 60, 3 }, { 300, 4 } })
  {
    const std::string path = GeneratedTree(dir, branches, levels);
    if (path.empty())
    {
      return 1;
    }
    trees.push_back(path);
  }
  std::printf("surface quality of vtkTreeRefinement's mesh (MaxTessellationLevel 64)\n");
  std::printf("%-28s %-32s %5s %6s %9s %7s %7s %7s %6s %8s %8s %8s\n",
    "tree",
    "view",
    "bark",
    "RL/DL",
    "triangles",
    ">20 %",
    ">40 %",
    ">60 %",
    "cuts",
    "trunk",
    "limbs",
    "median");
  for (const std::string& path : trees)
  {
    vtkNew<vtkXfrogReader> reader;
    reader->SetFileName(path.c_str());
    vtkNew<vtkTreeRemodeler> remodel;
    remodel->SetInputConnection(reader->GetOutputPort());
    remodel->Update();
    vtkPolyData* base = remodel->GetOutput();
    if (base->GetNumberOfCells() == 0)
    {
      std::fprintf(stderr, "%s: the remodel failed\n", path.c_str());
      return 1;
    }
    double centre[3];
    const double diagonal = treerender::CentreAndDiagonal(base, centre);
    const int up = treerender::TreeUpAxis(base);
    vtkPolyData* skeleton = remodel->GetOutput(1);
    {
      // The static mesh's knuckles: what the refinement should improve on; against the
      // sharp union and fillets of a few sizes (the default's is in the rows below too).
      // The first row: the measure as it was (every vertex near by against every tube).
      const treebench::KnuckleOptions defaults;
      for (const treebench::KnuckleOptions& options :
        std::vector<treebench::KnuckleOptions>{ { 0.0, 1, false },
          { 0.0, 1 },
          { defaults.Blend, 1 },
          { 0.0, defaults.Samples },
          { 0.2, defaults.Samples },
          defaults,
          { 0.8, defaults.Samples } })
      {
        treebench::SurfaceQuality q;
        std::string error;
        if (treebench::MeasureSurface(base, base, q, error, skeleton, options))
        {
          std::printf("%-28s base mesh knuckles, %s, fillet %.1f widths, %d samples per edge: %d "
                      "junctions, median %.3f, "
                      "worst %.3f, %d above 0.1 (%d worst on the child's faces; tube scale "
                      "%.3f)\n",
            path.substr(path.find_last_of('/') + 1).c_str(),
            options.CollarOnly ? "collar" : "as before",
            options.Blend,
            options.Samples,
            q.Junctions,
            q.MedianKnuckle,
            q.WorstKnuckle,
            q.KnucklesAboveGoal,
            q.KnucklesWorstOnChild,
            q.TubeScale);
        }
      }
    }
    for (const View& view : Views)
    {
      // As treerender::PlaceCamera places the renderer's camera.
      const double d = view.Diagonals * diagonal, azimuth = 0.5, elevation = 0.15;
      const int ahead = (up + 1) % 3, aside = (up + 2) % 3;
      double eye[3];
      eye[up] = centre[up] + d * std::sin(elevation);
      eye[ahead] = centre[ahead] + d * std::cos(elevation) * std::cos(azimuth);
      eye[aside] = centre[aside] + d * std::cos(elevation) * std::sin(azimuth);
      for (const bool bark : { false, true })
        for (const Variant& variant : levels)
        {
          const double roundingLevel = variant.Rounding, displacementLevel = variant.Displacement;
          vtkNew<vtkTreeRefinement> refine;
          refine->SetInputData(base);
          refine->SetCameraPosition(eye);
          refine->SetMaxTessellationLevel(64.0);
          refine->SetLevelFalloff(view.LevelFalloff);
          if (!bark)
          {
            refine->SetDisplacementScale(0.0);
          }
          refine->SetRoundingLevel(roundingLevel);
          refine->SetDisplacementLevel(displacementLevel);
          refine->SetChildWeightExponent(variant.ChildWeight);
          refine->SetDisplacementBandLimit(variant.BandLimit);
          refine->Update();
          treebench::SurfaceQuality q;
          std::string error;
          if (!treebench::MeasureSurface(base, refine->GetOutput(), q, error, skeleton))
          {
            std::fprintf(stderr, "%s: %s\n", path.c_str(), error.c_str());
            return 1;
          }
          treebench::SurfaceQuality before;
          treebench::MeasureSurface(
            base, refine->GetOutput(), before, error, skeleton, { 0.0, 1, false });
          const std::string name = path.substr(path.find_last_of('/') + 1);
          const double edges = q.Edges > 0 ? 100.0 / q.Edges : 0.0;
          std::printf("%-28s %-32s %5s %6s %9lld %7.2f %7.2f %7.2f %6d %8.3f %8.3f %8.3f\n",
            name.c_str(),
            view.Name,
            bark ? "yes" : "no",
            (Num(roundingLevel) + "/" + Num(displacementLevel) +
              (variant.Given >= 3 ? "/" + Num(variant.ChildWeight) : std::string()) +
              (variant.Given >= 4 ? "/" + Num(variant.BandLimit) : std::string()))
              .c_str(),
            static_cast<long long>(refine->GetOutput()->GetNumberOfCells()),
            q.EdgesAbove20 * edges,
            q.EdgesAbove40 * edges,
            q.EdgesAbove60 * edges,
            q.SectionsCut,
            q.TrunkRoundness,
            q.LimbRoundness,
            q.MedianRoundness);
          const double creases = q.EdgesAbove40 > 0 ? 100.0 / q.EdgesAbove40 : 0.0;
          std::printf("    >40 deg: %.0f %% beside level-1 faces, %.0f %% on blended faces (%.0f "
                      "%% at junctions, which hold %.0f %% of all edges), %.0f %% on "
                      "one-bone faces; %.0f %% across base faces. worst section: >= %d triangles "
                      "per base face, <= %d bones, base corners %.3f off; %d of the cuts on "
                      "the trunk; %d cuts left out, on another branch's surface; trunk cut at "
                      "eighths of its bones: %d sections, worst %.3f\n",
            q.CreasesLevel1 * creases,
            q.CreasesBlend * creases,
            q.CreasesJunction * creases,
            q.Edges > 0 ? 100.0 * q.EdgesJunction / q.Edges : 0.0,
            q.CreasesOneBone * creases,
            q.CreasesBorder * creases,
            q.WorstSectionFewestTriangles,
            q.WorstSectionMostBones,
            q.WorstSectionCornerSpread,
            q.TrunkSectionsCut,
            q.SectionsOnAnotherBranch,
            q.TrunkEighthsCut,
            q.TrunkEighthsRoundness);
          std::printf("    knuckles: %d junctions, collar protrusion over the child's width: "
                      "median %.3f, worst %.3f, %d above 0.1 (%d worst on the child's faces); "
                      "against the sharp union: median %.3f, worst %.3f; the measure as it "
                      "was: median %.3f, worst %.3f\n",
            q.Junctions,
            q.MedianKnuckle,
            q.WorstKnuckle,
            q.KnucklesAboveGoal,
            q.KnucklesWorstOnChild,
            q.SharpMedianKnuckle,
            q.SharpWorstKnuckle,
            before.MedianKnuckle,
            before.WorstKnuckle);
          std::printf("    by branch level (share of edges, share above 40 deg):");
          for (int l = 0; l < 5; ++l)
          {
            std::printf(" L%d %.0f %% %.1f %%;",
              l,
              q.Edges ? 100.0 * q.EdgesByLevel[l] / q.Edges : 0.0,
              q.EdgesByLevel[l] ? 100.0 * q.CreasesByLevel[l] / q.EdgesByLevel[l] : 0.0);
          }
          std::printf("\n");
        }
    }
  }
  std::printf(
    "RL/DL: RoundingLevel / DisplacementLevel (1/1: no rounding floor and the bark in full\n"
    "wherever the distance allows, as before issue 20); RL/DL/CW: and ChildWeightExponent\n"
    "(else the default, 3; 1: the children's first bones not sharpened); RL/DL/CW/BL: and\n"
    "DisplacementBandLimit (else the default, 1; -16: the bark map at full resolution).\n");
  std::printf(
    "creases: edges whose two triangles' normals differ by more than 20/40/60 degrees,\n"
    "away from branch tips; cuts: mid-bone sections of levels 0-2 away from openings;\n"
    "trunk, limbs: the worst (max - min) / mean radius of those sections (level 0,\n"
    "levels 1-2), median: of all of them; knuckles: how far the collar of each junction of\n"
    "a level 1-3 branch (faces weighing its parent or child bone and no other branch)\n"
    "stands outside the union of the two branches' round tubes, blended with a fillet of\n"
    "%.1f child widths (at most a quarter of that out), over the child's width.\n"
    "Goals (issue 20): under 1 %% above 40 degrees without bark, at most twice that with\n"
    "bark, roundness within 0.05, knuckle protrusion under 0.1.\n",
    treebench::KnuckleOptions().Blend);
  return 0;
}
