// SPDX-License-Identifier: BSD-3-Clause
// The GL-free parts of vtkTreeTessellationMapper (issue 15): the CPU culling decisions
// (Rendering/TreeRunCulling.h) and the shader assembly (Rendering/TreeTessellationShaders.h).
#include "TreeRunCulling.h"
#include "TreeTableLayout.h"
#include "TreeTessellationShaders.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace
{
using treeremodel::CullSphere;
using treeremodel::PatchRun;
using treeremodel::refine::Parameters;

// Model-to-eye of an unrotated camera `distance` in front of the origin (looking down -z),
// with the actor scaled by `scale` about the origin: eye = (s x, s y, s z - distance).
std::vector<double> EyeMatrix(double distance, double scale = 1.0)
{
  return { scale, 0, 0, 0, 0, scale, 0, 0, 0, 0, scale, -distance, 0, 0, 0, 1 };
}

PatchRun MakeRun(int level, double radius, double x = 0.0, double y = 0.0, double z = 0.0)
{
  PatchRun run;
  run.First = 0;
  run.Count = 1;
  run.Level = level;
  run.Centre[0] = x;
  run.Centre[1] = y;
  run.Centre[2] = z;
  run.Radius = radius;
  return run;
}

TEST(TreeRunCulling, RunBeyondItsCullDistanceIsCulledNearerKept)
{
  Parameters p;
  p.SetLevelCullDistance(2, 10.0);
  const std::vector<PatchRun> runs = {
    MakeRun(2, 1.0), MakeRun(1, 1.0), MakeRun(2, 1.0, 0, 0, 50)
  };
  // the eye 12 away: run 0's nearest point is 12 - 1 = 11 > 10: culled; level 1 has no
  // distance; run 2 is 50 - 12 = 38 from the eye, its nearest point 37: culled
  std::vector<double> m = EyeMatrix(12.0);
  std::vector<char> culled = treeremodel::CulledRuns(runs, m.data(), p);
  ASSERT_EQ(culled.size(), 3u);
  EXPECT_EQ(culled[0], 1);
  EXPECT_EQ(culled[1], 0);
  EXPECT_EQ(culled[2], 1);
  // the eye 10.5 away: nearest point 9.5, within: kept
  m = EyeMatrix(10.5);
  culled = treeremodel::CulledRuns(runs, m.data(), p);
  EXPECT_EQ(culled[0], 0);
  EXPECT_EQ(culled[1], 0);
  // at the margin: 11.0005 - 1 is within 10 * (1 + 1e-4), so kept (the GPU's float margin)
  m = EyeMatrix(11.0005);
  EXPECT_EQ(treeremodel::CulledRuns(runs, m.data(), p)[0], 0);
  m = EyeMatrix(11.002);
  EXPECT_EQ(treeremodel::CulledRuns(runs, m.data(), p)[0], 1);
}

TEST(TreeRunCulling, GivenDistancesDecideAsTheParameters)
{
  // the forest mapper's form: each run's distance computed once, then one test per instance
  Parameters p;
  p.SetLevelCullDistance(2, 10.0);
  p.SetLevelCullDistance(1, 30.0);
  const std::vector<PatchRun> runs = {
    MakeRun(2, 1.0), MakeRun(1, 1.0), MakeRun(0, 1.0), MakeRun(2, 1.0, 0, 0, 50)
  };
  const std::vector<double> cull = treeremodel::RunCullDistances(runs, p);
  EXPECT_EQ(cull, (std::vector<double>{ 10.0, 30.0, 0.0, 10.0 }));
  std::vector<char> mask(1, 7); // resized and overwritten
  for (const double distance : { 5.0, 10.5, 12.0, 40.0, 1e6 })
  {
    const std::vector<double> m = EyeMatrix(distance);
    const std::vector<char> expected = treeremodel::CulledRuns(runs, m.data(), p);
    const bool drawn = treeremodel::CullRunsInto(runs, m.data(), cull, mask);
    EXPECT_EQ(mask, expected) << "eye " << distance << " away";
    // level 0 has no cull distance, so some run is always drawn
    EXPECT_TRUE(drawn);
  }
  // only culled levels: nothing drawn from far away, something from near
  const std::vector<PatchRun> twigs = { MakeRun(2, 1.0), MakeRun(2, 1.0, 0, 0, 50) };
  const std::vector<double> twigCull = treeremodel::RunCullDistances(twigs, p);
  std::vector<double> m = EyeMatrix(1e6);
  EXPECT_FALSE(treeremodel::CullRunsInto(twigs, m.data(), twigCull, mask));
  EXPECT_EQ(mask, std::vector<char>(2, 1));
  m = EyeMatrix(5.0);
  EXPECT_TRUE(treeremodel::CullRunsInto(twigs, m.data(), twigCull, mask));
  EXPECT_EQ(mask, (std::vector<char>{ 0, 1 }));
}

TEST(TreeRunCulling, NoCullDistancesCullNothing)
{
  const Parameters p;
  const std::vector<PatchRun> runs = { MakeRun(0, 1.0), MakeRun(3, 1.0) };
  const std::vector<double> m = EyeMatrix(1e9);
  EXPECT_EQ(treeremodel::CulledRuns(runs, m.data(), p), std::vector<char>(2, 0));
}

TEST(TreeRunCulling, ActorScaleIsHonoured)
{
  Parameters p;
  p.SetLevelCullDistance(1, 10.0);
  // a run of radius 1 at (0, 0, 5): the eye 20 away sees it 15 away, less 1: culled; the
  // actor scaled by 3 puts it at 15 - 20 = -5 (5 in front), radius 3: kept
  const std::vector<PatchRun> runs = { MakeRun(1, 1.0, 0, 0, 5) };
  std::vector<double> m = EyeMatrix(20.0);
  EXPECT_EQ(treeremodel::CulledRuns(runs, m.data(), p)[0], 1);
  m = EyeMatrix(20.0, 3.0);
  EXPECT_EQ(treeremodel::CulledRuns(runs, m.data(), p)[0], 0);
  // the radius grows with the largest stretch: centre 13 away, radius 1 * 3 -> 10: kept,
  // where radius 1 unscaled would leave it culled
  const std::vector<PatchRun> side = { MakeRun(1, 1.0, 0, 0, 0) };
  m = EyeMatrix(13.0, 1.0);
  EXPECT_EQ(treeremodel::CulledRuns(side, m.data(), p)[0], 1);
  m = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 3, -13, 0, 0, 0, 1 }; // stretched along z only
  EXPECT_DOUBLE_EQ(treeremodel::LargestStretch(m.data()), 3.0);
  EXPECT_EQ(treeremodel::CulledRuns(side, m.data(), p)[0], 0);
}

TEST(TreeRunCulling, DeepestLevelDropsWithDistance)
{
  Parameters p;
  p.SetLevelCullDistance(1, 40.0);
  p.SetLevelCullDistance(2, 20.0);
  p.SetLevelCullDistance(3, 10.0);
  const int numLevels = 4;
  const std::vector<PatchRun> runs = { MakeRun(0, 2.0), MakeRun(1, 1.0), MakeRun(2, 1.0) };
  // level 3 only as bones: two bones of one branch along x
  treeremodel::CullBones bones;
  bones.Starts = { -1, 0, 0, 0, 0, 0 };
  bones.Ends = { 0, 0, 0, 1, 0, 0 };
  bones.Levels = { 3, 3 };
  bones.Branches = { 7, 7 };
  const std::vector<CullSphere> boneSpheres = treeremodel::BoneRunSpheres(bones, numLevels);
  ASSERT_EQ(boneSpheres.size(), 1u);
  EXPECT_EQ(boneSpheres[0].Level, 3);
  EXPECT_DOUBLE_EQ(boneSpheres[0].Radius, 1.0);
  const std::vector<CullSphere> levels = treeremodel::LevelSpheres(runs, boneSpheres, numLevels);
  ASSERT_EQ(levels.size(), 4u);
  std::vector<int> deepest;
  for (double d : { 5.0, 10.5, 15.0, 30.0, 60.0 })
  {
    const std::vector<double> m = EyeMatrix(d);
    deepest.push_back(
      treeremodel::DeepestDrawnLevel(runs, boneSpheres, levels, numLevels, m.data(), p));
  }
  EXPECT_EQ(deepest, (std::vector<int>{ 3, 3, 2, 1, 0 }));
  // without cull distances every level counts
  const std::vector<double> far = EyeMatrix(1e6);
  EXPECT_EQ(
    treeremodel::DeepestDrawnLevel(runs, boneSpheres, levels, numLevels, far.data(), Parameters()),
    3);
  // at 44, level 1's run (radius 1) is 43 away; an actor scaled by 4 makes its radius 4,
  // 40 away: within level 1's 40
  std::vector<double> m = EyeMatrix(44.0, 4.0);
  EXPECT_EQ(treeremodel::DeepestDrawnLevel(runs, boneSpheres, levels, numLevels, m.data(), p), 1);
  m = EyeMatrix(44.0, 1.0);
  EXPECT_EQ(treeremodel::DeepestDrawnLevel(runs, boneSpheres, levels, numLevels, m.data(), p), 0);
}

TEST(TreeRunCulling, TheLevelCacheAnswersOnlyForTheSameMatrixAndState)
{
  // vtkTreeTessellationMapper::GetDeepestDrawnLevel keeps its last answer in one: a moved
  // camera or actor (any bit of the matrix), new tables or new parameters must miss.
  treeremodel::DeepestLevelCache cache;
  const std::vector<double> m = EyeMatrix(30.0);
  EXPECT_EQ(cache.Find(m.data(), 5, 9), -2); // nothing kept yet
  cache.Store(m.data(), 5, 9, 1);
  EXPECT_EQ(cache.Find(m.data(), 5, 9), 1);
  std::vector<double> moved = m;
  moved[11] = std::nextafter(moved[11], 0.0); // the camera a hair nearer
  EXPECT_EQ(cache.Find(moved.data(), 5, 9), -2);
  const std::vector<double> scaled = EyeMatrix(30.0, 2.0); // the actor scaled
  EXPECT_EQ(cache.Find(scaled.data(), 5, 9), -2);
  EXPECT_EQ(cache.Find(m.data(), 6, 9), -2);  // the tables rebuilt
  EXPECT_EQ(cache.Find(m.data(), 5, 10), -2); // a cull distance set
  cache.Store(moved.data(), 5, 9, -1);        // "every level" is an answer too
  EXPECT_EQ(cache.Find(moved.data(), 5, 9), -1);
  EXPECT_EQ(cache.Find(m.data(), 5, 9), -2);
}

TEST(TreeRunCulling, BoneRunsSplitByLevelBranchAndLength)
{
  treeremodel::CullBones bones;
  // 20 bones of branch 1, level 1 (16 + 4), then one of branch 2, then one of level 5,
  // clamped to the tables' deepest level 2
  for (int b = 0; b < 22; ++b)
  {
    bones.Starts.insert(bones.Starts.end(), { double(b), 0, 0 });
    bones.Ends.insert(bones.Ends.end(), { double(b + 1), 0, 0 });
    bones.Levels.push_back(b < 21 ? 1 : 5);
    bones.Branches.push_back(b < 20 ? 1 : 2);
  }
  const std::vector<CullSphere> spheres = treeremodel::BoneRunSpheres(bones, 3);
  ASSERT_EQ(spheres.size(), 4u);
  EXPECT_DOUBLE_EQ(spheres[0].Centre[0], 8.0); // bones 0-15: x in [0, 16]
  EXPECT_DOUBLE_EQ(spheres[0].Radius, 8.0);
  EXPECT_DOUBLE_EQ(spheres[1].Centre[0], 18.0); // bones 16-19
  EXPECT_EQ(spheres[2].Level, 1);
  EXPECT_EQ(spheres[3].Level, 2);
  // the level sphere holds all of its spheres
  const std::vector<CullSphere> levels = treeremodel::LevelSpheres({}, spheres, 3);
  EXPECT_GE(levels[1].Radius, 10.5);
  EXPECT_DOUBLE_EQ(levels[2].Centre[0], 21.5);
}

// A fragment source of the shape vtkOpenGLPolyDataMapper::BuildShaders leaves for a lit,
// cell-coloured surface (its tags and inputs as VTK 9.1's vtkPolyDataFS has them).
std::string VTKLikeFragment()
{
  return "//VTK::System::Dec\n"
         "uniform float opacityUniform;\n"
         "//VTK::Normal::Dec\n"
         "in vec4 vertexVCVSOutput;\n"
         "uniform samplerBuffer textureC;\n"
         "//VTK::Output::Dec\n"
         "void main()\n"
         "{\n"
         "  vec4 texColor = texelFetchBuffer(textureC, gl_PrimitiveID + PrimitiveIDOffset);\n"
         "  //VTK::Normal::Impl\n"
         "  gl_FragData[0] = vec4(texColor.rgb * normalVCVSOutput.z, opacityUniform);\n"
         "  gl_FragData[1] = vec4(1.0);\n"
         "}\n";
}

TEST(TreeTessellationShaders, SourcesHaveDefinesAndNoUnreplacedTags)
{
  std::string fs = VTKLikeFragment();
  treeremodel::ReplaceFragmentNormal(fs);
  EXPECT_NE(fs.find("in vec3 normalVCVSOutput;"), std::string::npos);
  EXPECT_NE(fs.find("gl_FrontFacing"), std::string::npos);
  treeremodel::TessellationSources s;
  std::string why;
  ASSERT_TRUE(
    treeremodel::AssembleTessellationSources("", fs, "#define TREE_TEST_DEFINE\n", s, why))
    << why;
  const std::string layout = treeremodel::tables::TableLayoutGLSLDefines();
  ASSERT_FALSE(layout.empty());
  const std::string version = treeremodel::TessellationGLSLVersion();
  for (const std::string* stage : { &s.Vertex, &s.TessControl, &s.TessEvaluation, &s.Fragment })
  {
    EXPECT_EQ(stage->compare(0, version.size(), version), 0) << *stage;
    EXPECT_EQ(stage->find("#version", 1), std::string::npos) << *stage;
    for (const char* tag :
      { "//VTK::System::Dec", "//VTK::Output::Dec", "//TREE::", "gl_FragData" })
    {
      EXPECT_EQ(stage->find(tag), std::string::npos) << tag << " left in\n" << *stage;
    }
  }
  EXPECT_NE(s.TessControl.find(layout), std::string::npos);
  EXPECT_NE(s.TessEvaluation.find(layout), std::string::npos);
  for (const std::string* stage : { &s.Vertex, &s.TessControl, &s.TessEvaluation })
  {
    EXPECT_NE(stage->find("#define TREE_TEST_DEFINE"), std::string::npos);
  }
  // the evaluation stage feeds what the fragment stage reads, and the patch id
  EXPECT_NE(s.TessEvaluation.find("out vec4 vertexVCVSOutput;"), std::string::npos);
  EXPECT_NE(s.TessEvaluation.find("out vec3 normalVCVSOutput;"), std::string::npos);
  EXPECT_NE(s.TessEvaluation.find("vertexVCVSOutput = MCVCMatrix * position;"), std::string::npos);
  EXPECT_EQ(s.TessEvaluation.find("vertexColorVSOutput"), std::string::npos);
  EXPECT_NE(s.TessEvaluation.find("flat out int treePrimitiveId;"), std::string::npos);
  EXPECT_NE(s.TessEvaluation.find("treePrimitiveId = treePrimitiveBase + gl_PrimitiveID;"),
    std::string::npos);
  EXPECT_EQ(s.Fragment.find("gl_PrimitiveID"), std::string::npos);
  EXPECT_NE(s.Fragment.find("flat in int treePrimitiveId;"), std::string::npos);
  EXPECT_NE(s.Fragment.find("out vec4 fragOutput0;\nout vec4 fragOutput1;"), std::string::npos);
  EXPECT_EQ(s.FragmentOutputs, 2u);
  // the vertex stage reads no tables
  EXPECT_EQ(s.Vertex.find(layout), std::string::npos);
}

TEST(TreeTessellationShaders, RefusesWhatTessellationCannotFeed)
{
  treeremodel::TessellationSources s;
  std::string why;
  EXPECT_FALSE(treeremodel::AssembleTessellationSources(
    "", "//VTK::System::Dec\nin vec3 somethingVSOutput;\nvoid main() {}\n", "", s, why));
  EXPECT_NE(why.find("in vec3 somethingVSOutput;"), std::string::npos) << why;
  why.clear();
  EXPECT_FALSE(treeremodel::AssembleTessellationSources(
    "//VTK::System::Dec\nvoid main() {}\n", VTKLikeFragment(), "", s, why));
  EXPECT_NE(why.find("geometry stage"), std::string::npos) << why;
  // blanks alone are no geometry stage
  EXPECT_TRUE(treeremodel::AssembleTessellationSources(" \t ", VTKLikeFragment(), "", s, why));
}
}
