// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkQSMReader
 * @brief   Reads a quantitative structure model (a QSM cylinder table of a laser-scanned
 *          tree) into the skeleton that vtkSkeletonExtractor writes.
 *
 * Reads the cylinder tables of TreeQSM (its own .mat files, MAT 5, 7 or 7.3, and its text
 * export), SimpleForest and rTwig (CSV) and aRchi (CSV), told apart by their name (`.mat`)
 * and header, or any delimited table whose columns ColumnNames names. A .mat holds the
 * struct `QSM` of TreeQSM 2.3+ (the first model where it holds several, with a warning) or
 * TreeQSM 2.0's variables `Rad`, `Len`, `Sta`, `Axe`, `CPar`, `CExt`, `BoC`; its errors name
 * the cylinder's row where a text table's name its line (Core/QSMMatFile.h). The output is exactly
 * vtkSkeletonExtractor's contract (bones as lines, point `Width`, cell `BoneId`, `BranchId`,
 * `Level`, `ParentBoneId`, `PositionAlongBranch`, `NormalizedPosition`, the branch field data), so
 * vtkBranchWrapper, vtkTreeRemodeler and everything after them take it unchanged. On top:
 *
 * - field `MeasuredWidths` (1): the widths are the measured diameters (2 x radius), which
 *   vtkBranchWrapper's AUTOMATIC width model then keeps (Expression 1 applies only to
 *   cylinders without a radius, or when asked for with EXPRESSION_1);
 * - cell `QSMCylinderId` and `QSMCylinderCount`: the file id of a bone's first cylinder and
 *   how many cylinders the bone covers (simplification merges collinear runs);
 * - field `QSMBranchId`, `QSMBranchOrder`, `QSMBranchFirstCylinderId` per branch (the
 *   file's branch id and order, -1 where the file has none);
 * - field `QSMCylinderIds` and `QSMCylinderBone` per cylinder, in file order: join the
 *   results back to the table;
 * - field `QSMOrigin` (3): what was subtracted from the file's coordinates (see Recenter).
 *
 * Branches follow the parent links (see Core/QSMSkeleton.h): a branch continues into the
 * child of the same file branch, or without branch ids into its child of the longest
 * growth length. Levels are the depth in that hierarchy; names are `Stem` and
 * `Branch<file branch id>`; LevelNames are `Stem`, `Order1`, ...
 *
 * Bad input (a missing column, a parent that does not exist, a cycle, several roots,
 * non-positive or non-finite radii and lengths) is an error naming the file, the line and
 * the cylinder id; RequestData then returns 0 with an empty output. Tolerable oddities are
 * warnings, also listed by GetWarnings().
 *
 * @sa vtkXfrogReader vtkSkeletonExtractor vtkTreeRemodeler
 */
#ifndef vtkQSMReader_h
#define vtkQSMReader_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <string> // for std::string
#include <vector> // for std::vector

class TREEREMODELFILTERS_EXPORT vtkQSMReader : public vtkPolyDataAlgorithm
{
public:
  static vtkQSMReader* New();
  vtkTypeMacro(vtkQSMReader, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The table to read (.csv, .txt or TreeQSM's .mat). Default: none.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  enum Formats
  {
    AUTOMATIC = 0,    ///< from the header, or TreeQSM text when there is none
    SIMPLEFOREST = 1, ///< SimpleForest / rTwig CSV
    ARCHI = 2,        ///< aRchi CSV
    TREEQSM_TEXT = 3, ///< TreeQSM's headerless text export
    TREEQSM_MAT = 4   ///< TreeQSM's .mat (AUTOMATIC picks it for a `.mat` file name)
  };

  ///@{
  /// The format the file must have. Default: AUTOMATIC.
  vtkSetClampMacro(Format, int, AUTOMATIC, TREEQSM_MAT);
  vtkGetMacro(Format, int);
  ///@}

  ///@{
  /**
   * Names the columns of any other table: comma-separated `role=column` pairs, the column a
   * header name or a 1-based index, e.g. "id=cyl,parent=par,radius=r,startX=x0,...".
   * Roles: id parent startX startY startZ endX endY endZ axisX axisY axisZ length radius
   * branch branchOrder extension added. Default: empty (the format's own names).
   */
  vtkSetStringMacro(ColumnNames);
  vtkGetStringMacro(ColumnNames);
  ///@}

  ///@{
  /**
   * Merge runs of nearly collinear cylinders into one bone, so a 10^4-cylinder tree does
   * not need 10^4 bones. Default: on. GetNumberOfBones() reports the result.
   */
  vtkSetMacro(Simplify, bool);
  vtkGetMacro(Simplify, bool);
  vtkBooleanMacro(Simplify, bool);
  ///@}

  ///@{
  /**
   * How far a merged bone may pass from a dropped joint, as a fraction of the radius there
   * (and its width from the interpolated width, as a fraction of the width). Default: 0.5.
   */
  vtkSetClampMacro(SimplifyTolerance, double, 0.0, 10.0);
  vtkGetMacro(SimplifyTolerance, double);
  ///@}

  ///@{
  /**
   * A table with several cylinders without a parent holds several trees (a plot, a
   * forest): each such cylinder starts a stem, and TreeId / BranchTreeId say which tree
   * each bone and branch belongs to. Default: off, so such a table is an error naming the
   * parentless cylinders (a lost parent link would otherwise pass as a second tree).
   */
  vtkSetMacro(SeparateTrees, bool);
  vtkGetMacro(SeparateTrees, bool);
  vtkBooleanMacro(SeparateTrees, bool);
  ///@}

  enum RecenterModes
  {
    NEVER = 0,
    AUTOMATIC_RECENTER = 1, ///< when the tree lies over 100 diagonals from the origin
    ALWAYS = 2
  };

  ///@{
  /**
   * Shift the coordinates so the stem base is the origin (QSMOrigin keeps the shift).
   * Default: AUTOMATIC_RECENTER, for georeferenced tables, where float would lose
   * millimetres.
   */
  vtkSetClampMacro(Recenter, int, NEVER, ALWAYS);
  vtkGetMacro(Recenter, int);
  ///@}

  ///@{
  /// What the last successful read found.
  const char* GetFormatName() const { return this->FormatName.c_str(); }
  vtkIdType GetNumberOfCylinders() const { return this->NumberOfCylinders; }
  vtkIdType GetNumberOfAddedCylinders() const { return this->NumberOfAddedCylinders; }
  vtkIdType GetNumberOfBranches() const { return this->NumberOfBranches; }
  vtkIdType GetNumberOfBones() const { return this->NumberOfBones; }
  int GetNumberOfTrees() const { return this->NumberOfTrees; }
  int GetNumberOfOrders() const { return static_cast<int>(this->BranchesPerOrder.size()); }
  /// Branches of order (level) `order`, the stem being order 0.
  vtkIdType GetNumberOfBranchesInOrder(int order) const;
  /// Sum of the cylinder lengths.
  double GetTotalLength() const { return this->TotalLength; }
  /// Sum of pi r^2 l over the cylinders (the QSM's wood volume).
  double GetCylinderVolume() const { return this->CylinderVolume; }
  /// Subtracted from the file's coordinates (see Recenter).
  const double* GetOrigin() const { return this->Origin; }
  double GetReadTime() const { return this->ReadTime; }
  ///@}

  /// Non-fatal findings of the last read.
  const std::vector<std::string>& GetWarnings() const { return this->Warnings; }

protected:
  vtkQSMReader();
  ~vtkQSMReader() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  int Format = AUTOMATIC;
  char* ColumnNames = nullptr;
  bool Simplify = true;
  double SimplifyTolerance = 0.5;
  int Recenter = AUTOMATIC_RECENTER;
  bool SeparateTrees = false;

private:
  vtkQSMReader(const vtkQSMReader&) = delete;
  void operator=(const vtkQSMReader&) = delete;

  void ResetFindings();

  std::string FormatName;
  vtkIdType NumberOfCylinders = 0;
  vtkIdType NumberOfAddedCylinders = 0;
  vtkIdType NumberOfBranches = 0;
  vtkIdType NumberOfBones = 0;
  int NumberOfTrees = 0;
  std::vector<vtkIdType> BranchesPerOrder;
  double TotalLength = 0.0;
  double CylinderVolume = 0.0;
  double Origin[3] = { 0.0, 0.0, 0.0 };
  double ReadTime = 0.0;
  std::vector<std::string> Warnings;
};

#endif
