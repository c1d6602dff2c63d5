// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkBranchWrapper
 * @brief   Wraps a tree skeleton in ONE continuous, manifold, low-poly mesh per tree (3.2).
 *
 * From the trunk root each branch is walked to its tip placing a ring of four
 * vertices around every joint (parallel-transported frames, so rings do not twist)
 * and consecutive rings are joined by triangles. Where a child joins, two parallel
 * rings on the parent form a knuckle whose side facing the child is left open; its
 * four vertices become the child's first ring, so parent and child share them.
 * Tips are closed; the trunk base is the only boundary. The surface is checked in an
 * OpenMesh halfedge mesh. A skeleton of several trees (several trunks) gives one such
 * surface per tree, in one polydata.
 *
 * Input: the output of vtkSkeletonExtractor.
 * Output: triangles with cell data `BranchId`, `TreeId`, `Level`, `FaceArea`; point data
 * `TextureCoordinates` (u around, v along the branch; the active t-coords),
 * `BranchId`, `TreeId`, `JointId` (-1 for knuckle and apex vertices), and the construction
 * influences `InfluenceBones` / `InfluenceWeights` (8 components, -1/0 padded,
 * not normalised; vtkSkinWeighter turns them into skin weights). Field data: the
 * bone table the mapper needs (`BoneStart`, `BoneEnd`, `BoneLength`,
 * `BoneArcLength`, `BoneBranch`, `BoneLevel`, `BoneParent`, `BoneBranchLength`,
 * `BoneBranchWidthRange`, `BoneBranchRootWidth`, `BoneTree`), `BranchName`, `BranchLevel`,
 * `BranchParent`, `BranchTreeId`, and `BaseRing` (the point ids of each open trunk base,
 * 4 per tree).
 *
 * @sa vtkSkeletonExtractor vtkSkinWeighter
 */
#ifndef vtkBranchWrapper_h
#define vtkBranchWrapper_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <string> // for std::string
#include <vector> // for std::vector

class TREEREMODELFILTERS_EXPORT vtkBranchWrapper : public vtkPolyDataAlgorithm
{
public:
  static vtkBranchWrapper* New();
  vtkTypeMacro(vtkBranchWrapper, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum WidthModels
  {
    EXPRESSION_1 = 0, ///< the paper's 1/x curve from the parent's width at the attach point
    FILE_WIDTHS = 1,  ///< the widths of the file's cross-sections
    AUTOMATIC = 2     ///< FILE_WIDTHS for measured widths (a QSM), else EXPRESSION_1
  };

  ///@{
  /**
   * Where ring widths come from. Default: AUTOMATIC: the skeleton's own widths where they
   * were measured (its field data `MeasuredWidths` is 1, as vtkQSMReader writes), else
   * EXPRESSION_1 (paper, Expression 1), which falls smoothly to zero at each tip and
   * starts at the parent's width (Xfrog's squares are modelled, not measured).
   */
  vtkSetClampMacro(WidthModel, int, EXPRESSION_1, AUTOMATIC);
  vtkGetMacro(WidthModel, int);
  ///@}

  ///@{
  /**
   * Widths below this fraction of a branch's root width are raised to it so no
   * ring collapses (zero-width tips are closed by an apex vertex instead).
   * Default: 0.05.
   */
  vtkSetClampMacro(MinimumWidthFraction, double, 0.0, 1.0);
  vtkGetMacro(MinimumWidthFraction, double);
  ///@}

  /// Triangles per bone of the last output (the polygon budget).
  double GetTrianglesPerBone() const { return this->TrianglesPerBone; }

  /**
   * Children of the last output attached where their parent still ran inside the
   * grandparent: their knuckle sits where the parent emerges, which can be away from their
   * own bones (a known limit, see BranchWrapper.h).
   */
  vtkIdType GetNumberOfDisplacedBranches() const { return this->NumberOfDisplacedBranches; }

  /// Findings of the last execution (children narrowed to their opening on
  /// crowded limbs, displaced children...): printed only with DebugOn().
  const std::vector<std::string>& GetWarnings() const { return this->Warnings; }

protected:
  vtkBranchWrapper() = default;
  ~vtkBranchWrapper() override = default;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  int WidthModel = AUTOMATIC;
  double MinimumWidthFraction = 0.05;

private:
  vtkBranchWrapper(const vtkBranchWrapper&) = delete;
  // RequestData's work, so that its own skeleton is freed before the heap is trimmed.
  int Wrap(vtkPolyData* input, vtkPolyData* output);
  void operator=(const vtkBranchWrapper&) = delete;

  double TrianglesPerBone = 0.0;
  vtkIdType NumberOfDisplacedBranches = 0;
  std::vector<std::string> Warnings;
};

#endif
