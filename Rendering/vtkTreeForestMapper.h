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
 * Leaves are not drawn by this mapper (draw them per instance with vtkTreeLeafMapper).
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

#include <array>   // for the bounds' cache key
#include <cstdint> // for std::uintptr_t
#include <map>     // for the helpers
#include <memory>  // for std::unique_ptr
#include <vector>  // for the statistics

class vtkPartitionedDataSetCollection;
class vtkPolyData;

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
   * MinimumWidthFraction, JunctionFalloff, DisplacementScale, DisplacementLevel,
   * SetLevelCullDistance.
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
  treeremodel::refine::Parameters Parameters;

private:
  vtkTreeForestMapper(const vtkTreeForestMapper&) = delete;
  void operator=(const vtkTreeForestMapper&) = delete;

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

  struct SourceStats
  {
    vtkIdType SourceId = -1;
    vtkIdType Instances = 0;
    vtkIdType Drawn = 0;
    vtkIdType Primitives = 0;
    vtkIdType PoseArrays = 0;
  };
  std::map<std::pair<int, std::uintptr_t>, std::unique_ptr<Group>> Groups;
  std::vector<Group*> Order; // groups in order of their first block
  std::vector<SourceStats> Stats;
  std::map<vtkIdType, vtkIdType> InstancePrimitives;
  bool LastDrawTessellated = false;
  vtkIdType RetiredTableUploads = 0; // of helpers already dropped
  vtkIdType RetiredPoseUploads = 0;
  // The groups' cache: the input and the times that re-execution or an edit in place
  // changes, and what grouping depends on (everything but the poses).
  vtkPartitionedDataSetCollection* GroupedInput = nullptr; // compared, never dereferenced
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
