// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeForestMapper
 * @brief   Draws a forest (many placed trees) with one GPU table set per source tree.
 *
 * The input is a forest: a vtkPartitionedDataSetCollection whose block i is tree
 * instance i (docs/forests.md): a remodelled tree (vtkSkinWeighter's
 * output) with field data `TreeSourceId` (which distinct source tree it copies),
 * `TreePlacement` (16 components, the row-major model matrix placing it; missing:
 * identity) and optionally `BonePose` (its own pose). Blocks with no partition (trees
 * that failed, or other ranks') are skipped. A placement must be a rotation, a uniform
 * scale and a translation (what vtkTreeForestReader writes): the normals and the culling
 * distances assume it, so a block whose placement shears or scales unevenly is an error
 * naming the block, and is not drawn (the rest of the forest is).
 *
 * The instances are grouped once per change of the forest's structure, not per frame:
 * while only the blocks' poses change (a re-executed vtkWindAnimator makes new
 * partitions that share their geometry and placement), each instance just takes its
 * new poses (GetNumberOfGroupBuilds).
 *
 * Instances are grouped by `TreeSourceId` (without it, by their shared points
 * object). Each group is drawn by one internal vtkTreeTessellationMapper that uploads
 * the source's face, face-bone and bone tables once, and draws its instances with
 * instanced draws (glDrawElementsInstanced) per patch batch and per class of instances
 * whose same patch runs are culled (at most 16 classes; so no instance submits the
 * twigs that only farther ones cull): the instances'
 * placements and pose offsets are a buffer texture indexed by gl_InstanceID, the
 * tessellation stages apply the placement (so each patch's eye distance, level and
 * culling are its instance's own), and all instances' bone poses share one buffer
 * texture (a pose array shared by several instances is uploaded once; only the poses
 * go to the GPU again when they change). As with an actor matrix on
 * vtkTreeTessellationMapper, the refinement parameters (the same as
 * vtkTreeTessellationMapper's, under the same names and defaults) are distances from
 * the eye in world units, their defaults relative to the source tree's diagonal, and
 * the placement's scale does not change them.
 *
 * Distance: an instance beyond TessellationStartDistance draws its base mesh (level
 * 1 on every face); with SetLevelCullDistance(level, d) for the twig levels (2 and
 * up), beyond d only the trunk and limbs (levels 0-1) remain, face by face, so a far
 * tree loses its twigs patch by patch rather than at once. Instances outside the view
 * frustum, or whose every face is beyond its level's cull distance, are not drawn at
 * all (decided on the CPU each frame from the instance's bounding sphere and the
 * source tree's patch runs).
 *
 * Where tessellation is off or unavailable (see vtkTreeTessellationMapper), each
 * instance's base mesh is drawn through the standard path with the actor's matrix
 * times its placement (one draw per instance).
 *
 * Statistics of the last render, per source tree (in order of first block): its
 * TreeSourceId, instances, instances drawn, and the GL_PRIMITIVES_GENERATED count of
 * its draw. With PerInstanceStatistics on, every instance is drawn on its own, with
 * its own query (slower; for tests and diagnostics).
 *
 * Leaves: SetLeavesConnection (input port 1, optional) takes the forest's leaves, a
 * collection with the same blocks (vtkTreeRemodeler's port 2 for this forest): block i's
 * leaves are instance i's. Right after each source tree's bark, in the same pass (opaque,
 * alpha-tested, correct depth), its instances' leaves are drawn by one internal
 * vtkTreeLeafMapper per distinct leaf geometry (instances' leaves that share their points,
 * the remodeler's shallow copies, share one vertex upload) with one instanced draw
 * (glDrawElementsInstanced): per drawn instance a record of its placement, the eye in its
 * source's coordinates, its first pose and its flutter phase. The leaves are posed by their
 * bark instance's `BonePose`, from the bark's own pose table (a `BonePose` on the leaves'
 * block is not used), and drawn only for the instances whose bark is drawn (an instance
 * culled whole draws no leaves); leaves on culled twigs go with them (the bark's cull
 * distances, where it tessellates), and beyond LeafThinningStartDistance each instance's
 * leaves thin with its own eye distance (vtkTreeLeafMapper's thinning, world units). With
 * LeafFlutterStrength > 0 each leaf flutters on the GPU as vtkLeafFlutter turns it, each
 * instance with its own phase: instance k flutters as vtkLeafFlutter at the time
 * t + GetInstanceFlutterPhase(k) / (2 pi LeafFlutterFrequency), k its `ForestTreeId` (else its
 * block), t the forest's DATA_TIME_STEP (vtkWindAnimator's) or else LeafFlutterTime. Leaf
 * blocks that do not fit their bark (not leaves hung on its bones, another bone count) are
 * an error naming the block, and only their leaves are not drawn.
 *
 * A vtkMapper rather than a vtkCompositePolyDataMapper2: VTK 9.1's composite mapper
 * keeps one helper and one set of vertex buffers per block and draws each block on
 * its own; sharing by source and instancing is the pattern of vtkOpenGLGlyph3DMapper
 * (a vtkMapper with one instanced helper per source), which is followed here.
 *
 * @sa vtkTreeTessellationMapper
 */
#ifndef vtkTreeForestMapper_h
#define vtkTreeForestMapper_h

#include "TreeRefinementParameters.h"   // for the parameters and their accessors
#include "TreeRemodelRenderingModule.h" // for export macro
#include "vtkMapper.h"
#include "vtkSmartPointer.h" // for the leaf texture
#include "vtkWeakPointer.h"  // for the sources' primitive queries

#include <array>   // for the bounds' cache key
#include <cstdint> // for std::uintptr_t
#include <map>     // for the helpers
#include <memory>  // for std::unique_ptr
#include <string>  // for the leaves' errors
#include <vector>  // for the statistics

class vtkAlgorithmOutput;
class vtkPartitionedDataSetCollection;
class vtkPolyData;
class vtkTexture;
class vtkTreeTessellationMapper;

class TREEREMODELRENDERING_EXPORT vtkTreeForestMapper : public vtkMapper
{
public:
  static vtkTreeForestMapper* New();
  vtkTypeMacro(vtkTreeForestMapper, vtkMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Tessellate (on) or draw each instance's base mesh (off). Default: on.
  vtkSetMacro(Tessellation, bool);
  vtkGetMacro(Tessellation, bool);
  vtkBooleanMacro(Tessellation, bool);
  ///@}

  /**
   * The refinement parameters of vtkTreeTessellationMapper (same names, defaults and
   * ranges; see treeremodel::refine::Parameters): MaxTessellationLevel,
   * MaxTessellationDistance, TessellationStartDistance, LevelFalloff, RoundingLevel, WidthMode,
   * MinimumWidthFraction, JunctionFalloff, ChildWeightExponent, DisplacementScale,
   * DisplacementLevel, DisplacementBandLimit, SetLevelCullDistance.
   * They apply to every source tree (defaults relative to each source's diagonal).
   */
  vtkTreeRefinementParametersMacro(Parameters);

  ///@{
  /// Draw every instance on its own with its own primitive query, so that
  /// GetLastInstancePrimitivesGenerated is known. Default: off (one instanced draw per
  /// source tree and patch batch).
  vtkSetMacro(PerInstanceStatistics, bool);
  vtkGetMacro(PerInstanceStatistics, bool);
  vtkBooleanMacro(PerInstanceStatistics, bool);
  ///@}

  vtkPartitionedDataSetCollection* GetInput();

  ///@{
  /// The forest's leaves (input port 1, optional; see the class doc).
  void SetLeavesConnection(vtkAlgorithmOutput* output);
  void SetLeavesData(vtkDataObject* leaves);
  vtkPartitionedDataSetCollection* GetLeaves();
  ///@}

  ///@{
  /// Draw the leaves of the leaves input. Default: on.
  vtkSetMacro(DrawLeaves, bool);
  vtkGetMacro(DrawLeaves, bool);
  vtkBooleanMacro(DrawLeaves, bool);
  ///@}

  ///@{
  /// The leaves' texture (alpha-tested, vtkTreeLeafMapper::SetUpLeafActor). Default: null,
  /// the built-in leaf (vtkTreeLeafMapper::NewBuiltInLeafTexture).
  void SetLeafTexture(vtkTexture* texture);
  vtkTexture* GetLeafTexture();
  ///@}

  ///@{
  /// Each instance's leaf thinning with its distance (vtkTreeLeafMapper's Thinning*
  /// settings, the same defaults: start 0 = off, exponent 2, minimum fraction 0.1, fade
  /// width 0.25); distances in world units.
  vtkSetMacro(LeafThinningStartDistance, double);
  vtkGetMacro(LeafThinningStartDistance, double);
  vtkSetClampMacro(LeafThinningExponent, double, 0.0, 8.0);
  vtkGetMacro(LeafThinningExponent, double);
  vtkSetClampMacro(LeafThinningMinimumFraction, double, 0.001, 1.0);
  vtkGetMacro(LeafThinningMinimumFraction, double);
  vtkSetClampMacro(LeafThinningFadeWidth, double, 0.01, 4.0);
  vtkGetMacro(LeafThinningFadeWidth, double);
  ///@}

  ///@{
  /// The leaves' flutter on the GPU, as vtkLeafFlutter's (WindStrength, Amplitude,
  /// Frequency, Seed, Time): LeafFlutterStrength 0 (the default) keeps them still;
  /// amplitude 0.15 radians, 1.7 Hz, seed 2011; LeafFlutterTime (default 0) is used where the
  /// forest carries no DATA_TIME_STEP.
  vtkSetClampMacro(LeafFlutterStrength, double, 0.0, 100.0);
  vtkGetMacro(LeafFlutterStrength, double);
  vtkSetClampMacro(LeafFlutterAmplitude, double, 0.0, 1.0);
  vtkGetMacro(LeafFlutterAmplitude, double);
  vtkSetClampMacro(LeafFlutterFrequency, double, 0.0, 100.0);
  vtkGetMacro(LeafFlutterFrequency, double);
  vtkSetMacro(LeafFlutterSeed, unsigned int);
  vtkGetMacro(LeafFlutterSeed, unsigned int);
  vtkSetMacro(LeafFlutterTime, double);
  vtkGetMacro(LeafFlutterTime, double);
  ///@}

  /// The flutter phase of forest tree `id` (radians in [0, 2 pi): the golden-ratio sequence).
  static double GetInstanceFlutterPhase(vtkIdType id);

  /// Leaves drawn (neither culled nor thinned away) in the last render: of source tree s,
  /// in all, and of instance (block) i (-1 where its leaves were not drawn: the instance
  /// culled whole, or without leaves).
  vtkIdType GetLastSourceLeavesDrawn(int s) const;
  vtkIdType GetLastLeavesDrawn() const;
  vtkIdType GetLastInstanceLeavesDrawn(vtkIdType block) const;
  /// Instances whose leaves the last render drew.
  vtkIdType GetLastLeafInstancesDrawn() const;
  /// Distinct leaf geometries (one vertex upload and one instanced draw each) of the last
  /// render.
  vtkIdType GetNumberOfLeafGeometries() const { return this->LeafGeometries; }

  /// Distinct source trees of the last render.
  int GetNumberOfSourceTrees() const { return static_cast<int>(this->Stats.size()); }
  /// TreeSourceId of source tree s (-1 where the instances have none).
  vtkIdType GetSourceTreeId(int s) const;
  /// Instances of source tree s, and how many the last render drew.
  vtkIdType GetSourceInstances(int s) const;
  vtkIdType GetLastSourceInstancesDrawn(int s) const;
  /// GL_PRIMITIVES_GENERATED of source tree s's draws in the last render.
  vtkIdType GetLastSourcePrimitivesGenerated(int s) const;
  /// Sums over the source trees of the last render.
  vtkIdType GetLastInstancesDrawn() const;
  vtkIdType GetLastPrimitivesGenerated() const;
  /// Primitives of instance (block) i in the last render with PerInstanceStatistics;
  /// -1 where not known (statistics off, or no such drawn block).
  vtkIdType GetLastInstancePrimitivesGenerated(vtkIdType block) const;
  /// Whether the last render tessellated (every source tree that it drew).
  bool GetLastDrawTessellated() const { return this->LastDrawTessellated; }

  /// Uploads of face, face-bone and bone tables since the mapper was made (one per
  /// source tree while the geometry stays), and of the pose tables.
  vtkIdType GetNumberOfTableUploads() const;
  vtkIdType GetNumberOfPoseUploads() const;
  /// Distinct bone pose arrays in the last pose upload of source tree s.
  vtkIdType GetLastSourcePoseArrays(int s) const;

  /// Times the instances were grouped by source tree since the mapper was made: once per
  /// change of the forest's structure (its blocks, their partitions, placements, source
  /// ids and shared geometry), not when only the poses change (a re-executed
  /// vtkWindAnimator) or nothing does.
  vtkIdType GetNumberOfGroupBuilds() const { return this->GroupBuilds; }

  /// Bounds of instance (block) i in the forest's coordinates (its source tree's
  /// padded bounds, posed if it has poses, through its placement); false where the
  /// block is not drawn.
  bool GetInstanceBounds(vtkIdType block, double bounds[6]);

  /// Union of every instance's bounds; uninitialised for an empty forest.
  double* GetBounds() override;
  using Superclass::GetBounds;

  void Render(vtkRenderer* ren, vtkActor* act) override;
  void ReleaseGraphicsResources(vtkWindow* win) override;

  /// Internal: one source tree's state (defined in the .cxx).
  struct Group;

protected:
  vtkTreeForestMapper();
  ~vtkTreeForestMapper() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;

  bool Tessellation = true;
  bool PerInstanceStatistics = false;
  bool DrawLeaves = true;
  double LeafThinningStartDistance = 0.0;
  double LeafThinningExponent = 2.0;
  double LeafThinningMinimumFraction = 0.1;
  double LeafThinningFadeWidth = 0.25;
  double LeafFlutterStrength = 0.0;
  double LeafFlutterAmplitude = 0.15;
  double LeafFlutterFrequency = 1.7;
  unsigned int LeafFlutterSeed = 2011;
  double LeafFlutterTime = 0.0;
  treeremodel::refine::Parameters Parameters;

private:
  vtkTreeForestMapper(const vtkTreeForestMapper&) = delete;
  void operator=(const vtkTreeForestMapper&) = delete;

  /// Updates the bark's and the leaves' pipelines (unless Static).
  void UpdateInputs();
  /// Groups the instances again where the forest's structure changed (ForestStructure),
  /// else only takes the blocks' current poses; then passes the settings to the helpers.
  void UpdateGroups();
  /// Groups the input's instances by source tree, reporting the blocks it refuses.
  void BuildGroups();
  /// The group of `tree`'s source (made on first sight), its shared geometry refreshed on its
  /// first instance of this build.
  Group* GroupOf(vtkPolyData* tree, unsigned int block);
  /// Takes each instance's current BonePose array (the structure is unchanged).
  void RefreshPoses();
  /// Gives each group's instances their leaves (block for block), grouped by leaf geometry,
  /// reporting the leaf blocks it refuses.
  void BuildLeafGroups();
  /// Draws the leaves of `group`'s instances flagged in `drawn`, after its bark; the leaves
  /// drawn and the instances that drew theirs.
  std::array<vtkIdType, 2> RenderLeaves(vtkRenderer* ren,
    vtkActor* act,
    Group* group,
    const std::vector<char>& drawn);

  struct SourceStats
  {
    vtkIdType SourceId = -1;
    vtkIdType Instances = 0;
    vtkIdType Drawn = 0;
    vtkIdType Primitives = 0;
    // The source's one instanced draw: its primitive count is read from its query when
    // asked for (the helper's GetLastPrimitivesGenerated), not mid-frame, where reading it
    // would make the GL finish the frame's draws so far.
    vtkWeakPointer<vtkTreeTessellationMapper> PrimitivesFrom;
    vtkIdType PoseArrays = 0;
    vtkIdType Leaves = 0;
    vtkIdType LeafInstances = 0;
  };
  /// The source's primitives of the last render (read from its query if still pending).
  static vtkIdType PrimitivesOf(const SourceStats& stats);
  std::map<std::pair<int, std::uintptr_t>, std::unique_ptr<Group>> Groups;
  std::vector<Group*> Order; // groups in order of their first block
  std::vector<SourceStats> Stats;
  std::map<vtkIdType, vtkIdType> InstancePrimitives;
  std::map<vtkIdType, vtkIdType> InstanceLeaves;
  vtkIdType LeafGeometries = 0;
  vtkSmartPointer<vtkTexture> LeafTexture;
  struct LeafLook;
  std::unique_ptr<LeafLook> Look; // the leaves' actor
  bool LastDrawTessellated = false;
  vtkIdType RetiredTableUploads = 0; // of helpers already dropped
  vtkIdType RetiredPoseUploads = 0;
  // The groups' cache: the input and the times that re-execution or an edit in place
  // changes, and what grouping depends on (everything but the poses).
  vtkPartitionedDataSetCollection* GroupedInput = nullptr;  // compared, never dereferenced
  vtkPartitionedDataSetCollection* GroupedLeaves = nullptr; // compared, never dereferenced
  vtkMTimeType GroupedInputTime = 0;
  vtkMTimeType GroupedBlocksTime = 0;
  std::vector<std::uintptr_t> GroupedStructure;
  vtkIdType GroupBuilds = 0;
  // GetBounds' union, while the groups, poses and parameters stay
  std::array<vtkMTimeType, 4> BoundsKey = { { 0, 0, 0, 0 } };
  bool BoundsCached = false;
  vtkTimeStamp ParametersSyncTime;
};

#endif
