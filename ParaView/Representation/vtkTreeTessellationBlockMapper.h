// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeTessellationBlockMapper
 * @brief   Composite-data front of vtkTreeTessellationMapper and vtkTreeForestMapper, for
 *          ParaView's representations.
 *
 * ParaView's geometry representation hands its mapper a vtkMultiBlockDataSet (the
 * geometry filter's output wrapped into blocks; a vtkPartitionedDataSetCollection input
 * arrives as a multiblock too), while the tree mappers draw one vtkPolyData or one
 * vtkPartitionedDataSetCollection. This vtkCompositePolyDataMapper2 looks at the polydata
 * leaves of its input and picks one of three paths:
 *
 * - **forest**: some tree carries the forest arrays (`ForestTreeId`, `TreeSourceId` or
 *   `TreePlacement` in its field data: vtkTreeForestReader's trees, through Tree Remodel or
 *   Tree Wind). Every tree goes, one block each, into a collection drawn by an inner
 *   vtkTreeForestMapper (one table set per source tree, instanced, each instance with its
 *   placement, distance LOD, culling and leaves). The leaf blocks (IsLeafBlock) are its
 *   leaves, matched to their trees by `ForestTreeId`. The trees are shallow copies without
 *   the arrays ParaView's geometry filter adds (`vtkOriginalCellIds`...), which are new at
 *   each execution and would make the forest mapper upload its tables again. Drawn with the
 *   actor's vtkProperty in its solid colour (colouring by an array is not applied: a
 *   warning, once); not drawn in hardware selection passes (a forest is not pickable).
 * - **tree**: the single non-empty polydata that is not a leaf block is drawn by an inner
 *   vtkTreeTessellationMapper with the representation's actor and this mapper's colouring
 *   settings. The representation draws the leaf block with its own leaf actor.
 * - **standard**: several trees that are not a forest (or none) are drawn by the
 *   composite superclass, untessellated; several trees give a warning, once.
 *
 * Private to the ParaView plugin (not wrapped).
 */
#ifndef vtkTreeTessellationBlockMapper_h
#define vtkTreeTessellationBlockMapper_h

#include "vtkCompositePolyDataMapper2.h"
#include "vtkNew.h"          // for the inner mappers
#include "vtkSmartPointer.h" // for the forest's trees

#include <string> // for the forest statistics
#include <vector> // for ProcessSelectorPixelBuffers

class vtkPartitionedDataSetCollection;
class vtkPolyData;
class vtkTreeForestMapper;
class vtkTreeTessellationMapper;

class vtkTreeTessellationBlockMapper : public vtkCompositePolyDataMapper2
{
public:
  static vtkTreeTessellationBlockMapper* New();
  vtkTypeMacro(vtkTreeTessellationBlockMapper, vtkCompositePolyDataMapper2);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The mapper that draws one tree; its parameters are the representation's.
  vtkTreeTessellationMapper* GetTessellationMapper();

  /// The mapper that draws a forest; its parameters are the representation's.
  vtkTreeForestMapper* GetForestMapper();

  /// Whether `poly` holds leaves (cell `LeafId` and `LeafAttachPoint`, non-empty).
  static bool IsLeafBlock(vtkPolyData* poly);

  /// Whether `poly` is a forest's tree: field data `ForestTreeId`, `TreeSourceId` or
  /// `TreePlacement` (and not a leaf block).
  static bool IsForestTree(vtkPolyData* poly);

  /// Whether `data` (a polydata or a composite) holds a forest's tree: drawn by the
  /// forest path.
  static bool IsForest(vtkDataObject* data);

  /// The bounds the forest mapper gives `data` (a polydata or a composite) where it is a
  /// forest: each tree's padded bounds through its placement, the same that GetBounds gives
  /// when it is drawn. False (bounds untouched) where `data` is not a forest or is empty.
  bool ComputeForestBounds(vtkDataObject* data, double bounds[6]);

  /// The first leaf block of `data` (a polydata or a composite), or nullptr.
  static vtkPolyData* FindLeaves(vtkDataObject* data);

  /// Which path the last Render took.
  enum DrawPath
  {
    STANDARD = 0,
    TREE = 1,
    FOREST = 2
  };
  int GetLastDrawPath() const { return this->LastPath; }

  ///@{
  /// The inner mapper's statistics of the last draw (the forest mapper's totals for a
  /// forest: tessellated where every source tree was, posed where some tree had
  /// `BonePose`); not tessellated, not posed and -1 primitives where the last draw went
  /// through the standard composite path.
  bool GetLastDrawTessellated();
  bool GetLastDrawPosed();
  vtkIdType GetLastPrimitivesGenerated();
  ///@}

  /// Leaves the forest mapper drew in the last render (0 unless it was a forest's).
  vtkIdType GetLastForestLeavesDrawn();

  /**
   * The last draw's statistics as JSON: `path` ("standard", "tree" or "forest") and, for
   * a forest, `tessellated`, `primitives`, `leaves`, `instances_drawn`, `sources` (per
   * source tree: `id`, `instances`, `drawn`, `primitives`, `leaves`) and `instances` (per
   * tree, in the order of the input's blocks: `tree` (its ForestTreeId, -1 without),
   * `position` (its placement's translation), `primitives` (-1 unless the forest mapper's
   * PerInstanceStatistics is on) and `leaves` (-1 where its leaves were not drawn)).
   */
  const char* GetLastStatistics();

  void Render(vtkRenderer* ren, vtkActor* act) override;

  /// Hardware selection: the pass drawn by the inner tree mapper is read back by it.
  void ProcessSelectorPixelBuffers(vtkHardwareSelector* sel,
    std::vector<unsigned int>& pixeloffsets,
    vtkProp* prop) override;

  /// The inner mapper's bounds (grown for rounding and displacement, placed for a forest)
  /// when it draws.
  using Superclass::GetBounds;
  double* GetBounds() override;

  void ReleaseGraphicsResources(vtkWindow* win) override;

protected:
  vtkTreeTessellationBlockMapper();
  ~vtkTreeTessellationBlockMapper() override;

private:
  vtkTreeTessellationBlockMapper(const vtkTreeTessellationBlockMapper&) = delete;
  void operator=(const vtkTreeTessellationBlockMapper&) = delete;

  /// The input's polydata leaves: trees (non-empty, not leaf blocks) and leaf blocks.
  struct Contents
  {
    std::vector<vtkPolyData*> Trees;
    std::vector<vtkPolyData*> Leaves;
    bool Forest = false;
  };
  static void Survey(vtkDataObject* data, Contents& contents);

  /// Gives the inner mapper `tree` and this mapper's colouring settings.
  void UpdateInner(vtkPolyData* tree);
  /// Refills the forest mapper's collections where the delivered trees changed.
  void UpdateForest(const Contents& contents);

  vtkNew<vtkTreeTessellationMapper> Inner;
  vtkNew<vtkTreeForestMapper> Forest;
  vtkNew<vtkPartitionedDataSetCollection> ForestTrees;
  vtkNew<vtkPartitionedDataSetCollection> ForestLeaves;
  // what the collections were made from: each tree and leaf block (held, so that no other
  // object can take its address) and its MTime
  std::vector<std::pair<vtkSmartPointer<vtkPolyData>, vtkMTimeType>> ForestKey;
  bool ForestPosed = false;
  bool ForestHasLeaves = false;
  std::string Statistics;
  bool WarnedNotOneBlock = false;
  bool WarnedForestColors = false;
  int LastPath = STANDARD;
};

#endif
