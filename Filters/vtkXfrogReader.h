// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkXfrogReader
 * @brief   Reads an Xfrog OBJ export of a tree into one vtkPolyData of branches.
 *
 * Xfrog writes each branch as a group named `<LevelName><N>` (`Trunk1`,
 * `Branch12`, `twig_003`) holding one small square plane per segmentation point.
 * This reader parses the OBJ (memory-mapped, in parallel), recovers every
 * branch, its level and its cross-sections, and produces:
 *
 * - Output port 0: the branch faces, grouped by branch. Cell data `BranchId`,
 *   `Level`, `CrossSection` (index of the face's cross-section in its branch).
 *   Field data `BranchName`, `BranchLevel`, `LevelNames` (root level first),
 *   `BranchSectionOffset` (per branch plus one, into the section arrays),
 *   `SectionCenter` (3), `SectionWidth`, `SectionNormal` (3), and
 *   `BranchPieceParent`: where no branch groups separate the branches, the
 *   branch each piece hangs from, as the pieces' geometry gave the levels
 *   (-1 for a trunk, and for every branch of a file with branch groups).
 * - Output port 1: leaves and other non-branch groups. Cell data `LeafId` and
 *   `BranchId` (the branch each leaf sits on, -1 where it cannot be told).
 *
 * Also accepted: the tube form (rings joined into an open tube) and Arbaro's
 * layout (one group per level, one smoothing group per branch).
 *
 * Bad input (missing file, garbage, bad numbers or indices, no branches...)
 * raises an error naming the file and line; RequestData then returns 0 and
 * both outputs stay empty.
 *
 * @sa vtkSkeletonExtractor
 */
#ifndef vtkXfrogReader_h
#define vtkXfrogReader_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <memory> // for std::unique_ptr
#include <string> // for std::string
#include <vector> // for std::vector

class TREEREMODELFILTERS_EXPORT vtkXfrogReader : public vtkPolyDataAlgorithm
{
public:
  static vtkXfrogReader* New();
  vtkTypeMacro(vtkXfrogReader, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The OBJ file to read. Default: none.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /**
   * Level prefixes root level first, comma separated, e.g. "Trunk,Branch,Twig".
   * Default: empty, meaning the order is inferred (the root level holds the
   * trunks, one per tree, and widths fall with level); see GetLevelName() after Update().
   */
  vtkSetStringMacro(LevelNames);
  vtkGetStringMacro(LevelNames);
  ///@}

  ///@{
  /**
   * Comma separated, case-insensitive substrings of group names that are not
   * branches. Default: "leaf,leaves,needle,flower,blossom,frond,foliage".
   */
  vtkSetStringMacro(LeafPatterns);
  vtkGetStringMacro(LeafPatterns);
  ///@}

  ///@{
  /// Threads used to parse; 0 (default): treeremodel::DefaultThreadCount() (every core,
  /// unless the process or the calling job sets fewer: Core/ThreadCount.h).
  vtkSetClampMacro(NumberOfThreads, int, 0, 256);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  ///@{
  /// What the last successful read found.
  int GetNumberOfLevels() const;
  const char* GetLevelName(int level) const;
  vtkIdType GetNumberOfBranches() const { return this->NumberOfBranches; }
  vtkIdType GetNumberOfCrossSections() const { return this->NumberOfCrossSections; }
  vtkIdType GetNumberOfLeaves() const { return this->NumberOfLeaves; }
  bool GetLevelsWereInferred() const { return this->LevelsWereInferred; }
  /// Seconds the last read took (parse + build).
  double GetReadTime() const { return this->ReadTime; }
  ///@}

  /// Non-fatal findings of the last read (duplicates merged, odd groups...).
  const std::vector<std::string>& GetWarnings() const { return this->Warnings; }

protected:
  vtkXfrogReader();
  ~vtkXfrogReader() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  char* LevelNames = nullptr;
  char* LeafPatterns = nullptr;
  int NumberOfThreads = 0;

private:
  vtkXfrogReader(const vtkXfrogReader&) = delete;
  void operator=(const vtkXfrogReader&) = delete;

  std::vector<std::string> FoundLevelNames;
  std::vector<std::string> Warnings;
  vtkIdType NumberOfBranches = 0;
  vtkIdType NumberOfCrossSections = 0;
  vtkIdType NumberOfLeaves = 0;
  bool LevelsWereInferred = false;
  double ReadTime = 0.0;
};

#endif
