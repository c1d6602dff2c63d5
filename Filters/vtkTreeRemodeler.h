// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeRemodeler
 * @brief   The whole remodelling in one filter: skeleton, wrapper and skin weights.
 *
 * Runs vtkSkeletonExtractor, vtkBranchWrapper and vtkSkinWeighter, in that order,
 * on a shallow copy of its input, in a private pipeline that is re-executed only
 * when this filter executes. The parameters below are forwarded to those filters
 * and have their defaults; for the others, build the chain stage by stage.
 *
 * Input: port 0 of vtkXfrogReader (the branches and their branch and section
 * tables), or a skeleton (vtkQSMReader's output, or a saved vtkSkeletonExtractor
 * output), which skips the skeleton stage and is passed on to port 1 as it is; Simplify
 * and OrphanPolicy then do not apply. Output port 0: vtkSkinWeighter's output, the skinned base
 * mesh with every array of the wrapper and the weighter (see docs/design.md). Output port 1:
 * vtkSkeletonExtractor's output, the bones as lines with the branch hierarchy.
 *
 * Leaves: input port 1 (optional) takes the reader's leaves (vtkXfrogReader's port 1;
 * `SetLeavesConnection`). Output port 2 (`GetLeavesOutput`) then holds them hung on the
 * bones by vtkLeafAttacher: point `BoneIds`/`BoneWeights`, cell `LeafBone`,
 * `LeafAttachPoint`, `LeafSize`, `LeafNormal`, `TreeId` and the mesh's bone table, so
 * vtkWindAnimator and vtkSkinDeformer pose them as the bark. Without leaves (no
 * connection, an empty input, a skeleton input) output port 2 is empty.
 *
 * Progress runs 0-0.3 over the skeleton, 0.3-0.8 over the wrapper and 0.8-1 over
 * the weights. The stages' warnings are repeated as this filter's warnings.
 *
 * @warning If a stage fails, RequestData returns 0 with an error that names the
 * stage and repeats its message, and both outputs are empty.
 *
 * Forests: a vtkPartitionedDataSetCollection input (vtkTreeForestReader's output, its
 * leaves on input port 1) makes all three outputs collections with the same blocks, names
 * and field data (`FailedTrees`, `ForestUpAxis`). Each distinct `TreeSourceId` (each block,
 * where a block has none) is remodelled once, in a private filter chain of its own, the
 * sources in parallel over the cores (vtkSMPTools; each source's stages then run on one
 * thread, treeremodel::ScopedThreadCount, so trees x threads do not oversubscribe the
 * cores; a forest of one source keeps them all); its instances get shallow copies of
 * the result (the same points, cells and arrays) with their own field data, carrying
 * their `ForestTreeId`, `TreeSourceId`, `TreeSource` and `TreePlacement`; of a source
 * without leaves, every instance's block on port 2 holds one shared empty vtkPolyData (its
 * field data only `TreeSourceId` and `TreeSource`), so a large stand holds one, not one per
 * instance. Blocks without a partition stay empty. A tree that fails goes to `FailedTrees`
 * ("FILE: message") with a warning, its blocks left empty; with Strict it is an error
 * (RequestData returns 0, all outputs empty), and so it is, Strict or not, when every tree
 * fails. Progress runs over the sources.
 *
 * @sa vtkXfrogReader vtkSkeletonExtractor vtkBranchWrapper vtkSkinWeighter
 */
#ifndef vtkTreeRemodeler_h
#define vtkTreeRemodeler_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkBranchWrapper.h"         // for WidthModels
#include "vtkPolyDataAlgorithm.h"
#include "vtkSkeletonExtractor.h" // for OrphanPolicies

#include <string> // for std::string
#include <vector> // for std::vector

class vtkPartitionedDataSetCollection;

class TREEREMODELFILTERS_EXPORT vtkTreeRemodeler : public vtkPolyDataAlgorithm
{
public:
  static vtkTreeRemodeler* New();
  vtkTypeMacro(vtkTreeRemodeler, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * vtkSkeletonExtractor's Simplify: redefine every branch above the lowest level
   * by its root and its children's roots (paper 3.1). Default: on.
   */
  vtkSetMacro(Simplify, bool);
  vtkGetMacro(Simplify, bool);
  vtkBooleanMacro(Simplify, bool);
  ///@}

  ///@{
  /**
   * vtkSkeletonExtractor's OrphanPolicy: attach orphans to the nearest lower level,
   * or drop them (vtkSkeletonExtractor::OrphanPolicies). Default:
   * ATTACH_TO_NEAREST_LOWER_LEVEL.
   */
  vtkSetClampMacro(OrphanPolicy,
    int,
    vtkSkeletonExtractor::ATTACH_TO_NEAREST_LOWER_LEVEL,
    vtkSkeletonExtractor::DROP_ORPHANS);
  vtkGetMacro(OrphanPolicy, int);
  ///@}

  ///@{
  /**
   * vtkBranchWrapper's WidthModel: ring widths from Expression 1, from the file's
   * cross-sections, or AUTOMATIC: measured widths (a QSM) as they are, Expression 1 for
   * modelled ones (vtkBranchWrapper::WidthModels). Default: AUTOMATIC.
   */
  vtkSetClampMacro(WidthModel, int, vtkBranchWrapper::EXPRESSION_1, vtkBranchWrapper::AUTOMATIC);
  vtkGetMacro(WidthModel, int);
  ///@}

  ///@{
  /// A forest input: a tree that fails fails the whole execution. Default: off.
  vtkSetMacro(Strict, bool);
  vtkGetMacro(Strict, bool);
  vtkBooleanMacro(Strict, bool);
  ///@}

  /// The skeleton (output port 1).
  vtkPolyData* GetSkeletonOutput();

  /// Output `port` for a forest input (null for a vtkPolyData input).
  vtkPartitionedDataSetCollection* GetForestOutput(int port = 0);

  /// A forest input: the trees that failed in the last execution ("FILE: message").
  const std::vector<std::string>& GetFailures() const { return this->Failures; }

  /// The reader's leaves (input port 1, optional).
  void SetLeavesConnection(vtkAlgorithmOutput* output) { this->SetInputConnection(1, output); }
  void SetLeavesData(vtkDataObject* leaves) { this->SetInputData(1, leaves); }

  /// The leaves hung on the bones (output port 2; empty without leaves).
  vtkPolyData* GetLeavesOutput();

  /// vtkBranchWrapper::GetTrianglesPerBone() of the last execution.
  double GetTrianglesPerBone() const { return this->TrianglesPerBone; }

  /// vtkBranchWrapper::GetWarnings() of the last execution (its findings are debug
  /// output there, so they are not repeated as warnings here either).
  const std::vector<std::string>& GetWrapperWarnings() const { return this->WrapperWarnings; }

protected:
  vtkTreeRemodeler();
  ~vtkTreeRemodeler() override = default;

  vtkTypeBool ProcessRequest(vtkInformation*,
    vtkInformationVector**,
    vtkInformationVector*) override;
  int FillInputPortInformation(int port, vtkInformation* info) override;
  int FillOutputPortInformation(int port, vtkInformation* info) override;
  int RequestDataObject(vtkInformation*, vtkInformationVector**, vtkInformationVector*);
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestForest(vtkPartitionedDataSetCollection* input,
    vtkPartitionedDataSetCollection* leaves,
    vtkPartitionedDataSetCollection* outputs[3]);

  bool Simplify = true;
  int OrphanPolicy = vtkSkeletonExtractor::ATTACH_TO_NEAREST_LOWER_LEVEL;
  int WidthModel = vtkBranchWrapper::AUTOMATIC;
  bool Strict = false;

private:
  vtkTreeRemodeler(const vtkTreeRemodeler&) = delete;
  void operator=(const vtkTreeRemodeler&) = delete;

  // RequestData's passes for one tree. The stages in order (`skeleton` null for a skeleton
  // input), progress mapped into this filter's; false, with an error naming the stage.
  bool RunStages(vtkAlgorithm* skeleton, vtkAlgorithm* wrapper, vtkAlgorithm* weighter);
  // The leaves on the weighted mesh's bones into `leavesOutput`; false, with an error.
  bool AttachLeaves(vtkPolyData* leavesInput,
    vtkPolyData* mesh,
    vtkPolyData* bones,
    vtkPolyData* leavesOutput);

  double TrianglesPerBone = 0.0;
  std::vector<std::string> WrapperWarnings;
  std::vector<std::string> Failures;
};

#endif
