// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkWindAnimator
 * @brief   Bone poses of a remodelled tree in the wind, at the time the pipeline asks for.
 *
 * Input: a mesh with vtkBranchWrapper's bone table in field data (`BoneStart`,
 * `BoneEnd`, `BoneParent`, `BoneLevel`, `BoneBranch`, `BoneBranchLength`,
 * `BoneBranchRootWidth`), normally vtkSkinWeighter's output.
 *
 * Output: the input (shallow copy: no array is copied, so the mapper re-uploads
 * only the poses) plus field data `BonePose`, one rigid rest-to-posed transform per
 * bone (12 floats: the rows of [R | t]). The poses are stacked from the trunk to the
 * tips along `BoneParent`: each bone turns about its own start, which its parent
 * carries, so joints stay closed. Each branch bends downwind by an angle that grows
 * with its slenderness (length over root width) and with its level, spread over
 * its bones, and sways along and across the wind at a frequency and phase of its
 * own; gusts raise the strength smoothly over time. Everything is a function of the
 * time and the Seed: the same time gives the same pose.
 *
 * Time: the filter reports TIME_STEPS (NumberOfTimeSteps steps evenly over
 * TimeRange) and TIME_RANGE, so VTK's time requests (UpdateTimeStep) and
 * ParaView's animation toolbar drive it; without a time request it uses Time.
 * vtkTreeTessellationMapper draws the posed tree, vtkTreeRefinement refines it and
 * vtkSkinDeformer poses the base mesh on the CPU.
 *
 * Forests: a vtkPartitionedDataSetCollection (vtkTreeRemodeler's forest output) gives a
 * collection of the same blocks, posed tree by tree (instances keep their shared geometry
 * and get a BonePose of their own; progress runs over the blocks). A tree with `TreePlacement`
 * lives in its source coordinates: WindDirection, given in forest coordinates (keep it across the
 * up axis), is turned into them, and the tree is posed at the time minus (its position along the
 * wind direction) / GustFrontSpeed, so one gust front crosses the stand and trees that stand alike
 * move alike.
 *
 * Level of detail: with MaximumPosedLevel L >= 0, only the bones that drawing the levels
 * <= L needs are posed (bones of those levels, bones that faces of those levels are
 * weighted to, and their ancestors), exactly as without the limit; every other bone gets
 * the rest pose. vtkTreeTessellationMapper::GetDeepestDrawnLevel tells, before a frame,
 * which level the mapper can draw at most: a far tree whose twigs are culled costs only
 * the poses of its trunk and limbs.
 *
 * Posed bones: where some bones were left out, the single tree's `BonePose` array carries
 * POSED_BONES() in its information: the ids of the posed bones, ascending; every other bone
 * holds the rest (identity) pose. vtkTreeTessellationMapper then keeps the bounds and pose
 * rows of the unposed bones and, frame after frame, packs and uploads only the posed ones.
 * Where every bone is posed (and for a forest's trees) the key is absent.
 *
 * The single tree's `BonePose` array is reused between executions when its size fits and
 * nothing but the output holds it (its values change in place and it is marked modified);
 * an array that another object keeps a reference to is left as it is. The checked bone
 * table is kept while the input is unchanged.
 *
 * @sa vtkSkinDeformer vtkTreeTessellationMapper vtkTreeRefinement
 */
#ifndef vtkWindAnimator_h
#define vtkWindAnimator_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include "vtkSmartPointer.h" // for vtkSmartPointer

#include <array>  // for std::array
#include <memory> // for std::unique_ptr
#include <vector> // for std::vector

class vtkFloatArray;
class vtkInformationIntegerVectorKey;
namespace treeremodel
{
struct BoneTable;
struct WindParameters;
}

class TREEREMODELFILTERS_EXPORT vtkWindAnimator : public vtkPolyDataAlgorithm
{
public:
  static vtkWindAnimator* New();
  vtkTypeMacro(vtkWindAnimator, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Strength of the wind: scales every bend. 0 gives the rest pose exactly.
   * Default: 1 (a breeze: twigs bend by tens of degrees, the trunk by a few).
   */
  vtkSetClampMacro(WindStrength, double, 0.0, 100.0);
  vtkGetMacro(WindStrength, double);
  ///@}

  ///@{
  /**
   * Where the wind blows to, in model coordinates; only its part across the trunk
   * counts. Default: (1, 0, 0).
   */
  vtkSetVector3Macro(WindDirection, double);
  vtkGetVector3Macro(WindDirection, double);
  ///@}

  ///@{
  /**
   * Gusts add up to GustStrength times the strength, GustFrequency times a second
   * (smooth, irregular). Defaults: 0.6 and 0.15 Hz.
   */
  vtkSetClampMacro(GustStrength, double, 0.0, 100.0);
  vtkGetMacro(GustStrength, double);
  vtkSetClampMacro(GustFrequency, double, 0.0, 100.0);
  vtkGetMacro(GustFrequency, double);
  ///@}

  ///@{
  /**
   * Several trees in one input (several trunks, TreeId): a gust front crosses them downwind
   * at this speed, in world units per second, so each tree gets the gusts when the front
   * reaches its trunk (plus up to half a second of its own), and neighbours sway alike.
   * One tree is not affected. A forest's trees get the same front (see Forests above).
   * Default: 4.
   */
  vtkSetClampMacro(GustFrontSpeed, double, 1e-6, 1e6);
  vtkGetMacro(GustFrontSpeed, double);
  ///@}

  ///@{
  /**
   * Sway frequency of the trunk level in Hz; each level up sways 40% faster, and
   * every branch gets a random ±20%. Default: 0.5.
   */
  vtkSetClampMacro(SwayFrequency, double, 0.0, 100.0);
  vtkGetMacro(SwayFrequency, double);
  ///@}

  ///@{
  /**
   * Scales how far a branch of a given slenderness bends (stiff wood < 1 < supple).
   * Default: 1.
   */
  vtkSetClampMacro(Flexibility, double, 0.0, 100.0);
  vtkGetMacro(Flexibility, double);
  ///@}

  ///@{
  /// Seed of the per-branch phases and frequencies and of the gusts. Default: 2011.
  vtkSetMacro(Seed, unsigned int);
  vtkGetMacro(Seed, unsigned int);
  ///@}

  ///@{
  /// Time (seconds) used when the pipeline requests none. Default: 0.
  vtkSetMacro(Time, double);
  vtkGetMacro(Time, double);
  ///@}

  ///@{
  /**
   * The time range and number of steps reported to the pipeline (TIME_STEPS,
   * TIME_RANGE). Any time may be requested, not only the steps; 0 steps reports
   * only the range. Defaults: 0 to 10 s, 241 steps (24 per second).
   */
  vtkSetVector2Macro(TimeRange, double);
  vtkGetVector2Macro(TimeRange, double);
  vtkSetClampMacro(NumberOfTimeSteps, int, 0, VTK_INT_MAX);
  vtkGetMacro(NumberOfTimeSteps, int);
  ///@}

  ///@{
  /**
   * Deepest branch level whose bones are posed (see Level of detail above); bones that
   * only deeper levels need keep the rest pose, for a renderer that will not draw them.
   * -1 (the default): every bone.
   */
  vtkSetClampMacro(MaximumPosedLevel, int, -1, VTK_INT_MAX);
  vtkGetMacro(MaximumPosedLevel, int);
  ///@}

  /// Bones the last execution posed (the rest were left at the rest pose).
  vtkIdType GetLastPosedBones() const { return this->LastPosedBones; }

  /**
   * Key on the information of the output's `BonePose` array (one tree): the ids, ascending,
   * of the bones posed; every bone not listed holds the identity pose. Absent where every
   * bone is posed. A consumer may keep what it derived from the unlisted bones while the
   * list stays the same.
   */
  static vtkInformationIntegerVectorKey* POSED_BONES();

  /// The time the last output was posed at.
  double GetLastTime() const { return this->LastTime; }

protected:
  vtkWindAnimator();
  ~vtkWindAnimator() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  vtkTypeBool ProcessRequest(vtkInformation*,
    vtkInformationVector**,
    vtkInformationVector*) override;
  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  /// Poses one tree at `time` (forest coordinates) into `output`; 0 with an error if it cannot.
  /// `reuse`: write into the array of the last execution where it fits (one tree only).
  int PoseTree(vtkPolyData* input, vtkPolyData* output, double time, bool reuse = false);

  double WindStrength = 1.0;
  double WindDirection[3] = { 1.0, 0.0, 0.0 };
  double GustStrength = 0.6;
  double GustFrequency = 0.15;
  double GustFrontSpeed = 4.0;
  double SwayFrequency = 0.5;
  double Flexibility = 1.0;
  unsigned int Seed = 2011;
  double Time = 0.0;
  double TimeRange[2] = { 0.0, 10.0 };
  int NumberOfTimeSteps = 241;
  int MaximumPosedLevel = -1;

private:
  vtkWindAnimator(const vtkWindAnimator&) = delete;
  void operator=(const vtkWindAnimator&) = delete;

  double LastTime = 0.0;
  vtkIdType LastPosedBones = 0;
  struct PoseCache;
  std::unique_ptr<PoseCache> Cache;

  // PoseTree's passes. The bone table checked (and, with `reuse`, cached with each bone's
  // posed level); false, with an error, if invalid.
  bool ReadBones(vtkPolyData* input, bool reuse, treeremodel::BoneTable& bones);
  // The wind and time in the tree's own frame (its TreePlacement); false if not finite.
  bool TreeWind(vtkPolyData* input, treeremodel::WindParameters& wind, double& time);
  // The bones MaximumPosedLevel poses; with `reuse`, the cache's workspace prepared for them.
  void ChooseBonesToPose(vtkPolyData* input,
    const treeremodel::BoneTable& bones,
    bool reuse,
    std::vector<char>& mask);
  // The BonePose array, with `reuse` the last one written in place where nothing else holds it.
  vtkSmartPointer<vtkFloatArray> PoseArray(const std::vector<std::array<float, 12>>& poses,
    bool reuse);
};

#endif
