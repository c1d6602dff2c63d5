// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeTessellationBlockMapper
 * @brief   Composite-data front of vtkTreeTessellationMapper, for ParaView's representations.
 *
 * ParaView's geometry representation hands its mapper a vtkMultiBlockDataSet (the
 * geometry filter's output wrapped into blocks), while vtkTreeTessellationMapper
 * draws one vtkPolyData. This vtkCompositePolyDataMapper2 finds the single non-empty
 * polydata leaf of its input and draws it with an inner vtkTreeTessellationMapper,
 * with the representation's actor (so its vtkProperty: colour, lighting, opacity)
 * and this mapper's colouring settings. A leaf block (IsLeafBlock: vtkLeafAttacher's
 * leaves, Tree Remodel's Leaves output grouped with its Mesh) is not the tree: the
 * representation draws it with its own leaf actor. Inputs with several other non-empty
 * leaves (or none) are drawn by the standard composite path, with a warning once.
 *
 * Private to the ParaView plugin (not wrapped).
 */
#ifndef vtkTreeTessellationBlockMapper_h
#define vtkTreeTessellationBlockMapper_h

#include "vtkCompositePolyDataMapper2.h"
#include "vtkNew.h" // for the inner mapper

#include <vector> // for ProcessSelectorPixelBuffers

class vtkPolyData;
class vtkTreeTessellationMapper;

class vtkTreeTessellationBlockMapper : public vtkCompositePolyDataMapper2
{
public:
  static vtkTreeTessellationBlockMapper* New();
  vtkTypeMacro(vtkTreeTessellationBlockMapper, vtkCompositePolyDataMapper2);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The mapper that draws the tree; its parameters are the representation's.
  vtkTreeTessellationMapper* GetTessellationMapper();

  /// Whether `poly` holds leaves (cell `LeafId` and `LeafAttachPoint`, non-empty).
  static bool IsLeafBlock(vtkPolyData* poly);

  /// The first leaf block of `data` (a polydata or a composite), or nullptr.
  static vtkPolyData* FindLeaves(vtkDataObject* data);

  ///@{
  /// The inner mapper's statistics of the last draw; not tessellated, not posed and -1
  /// primitives where the last draw went through the standard composite path.
  bool GetLastDrawTessellated();
  bool GetLastDrawPosed();
  vtkIdType GetLastPrimitivesGenerated();
  ///@}

  void Render(vtkRenderer* ren, vtkActor* act) override;

  /// Hardware selection: the pass drawn by the inner mapper is read back by it.
  void ProcessSelectorPixelBuffers(vtkHardwareSelector* sel,
    std::vector<unsigned int>& pixeloffsets,
    vtkProp* prop) override;

  /// The inner mapper's bounds (grown for rounding and displacement) when it draws.
  using Superclass::GetBounds;
  double* GetBounds() override;

  void ReleaseGraphicsResources(vtkWindow* win) override;

protected:
  vtkTreeTessellationBlockMapper();
  ~vtkTreeTessellationBlockMapper() override;

private:
  vtkTreeTessellationBlockMapper(const vtkTreeTessellationBlockMapper&) = delete;
  void operator=(const vtkTreeTessellationBlockMapper&) = delete;

  /// The one non-empty polydata of the input, or nullptr.
  vtkPolyData* FindTree();
  /// Gives the inner mapper `tree` and this mapper's colouring settings.
  void UpdateInner(vtkPolyData* tree);

  vtkNew<vtkTreeTessellationMapper> Inner;
  bool WarnedNotOneBlock = false;
  bool InnerDrew = false; // the last Render went to the inner mapper
};

#endif
