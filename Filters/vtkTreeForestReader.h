// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeForestReader
 * @brief   Reads a forest: many tree files, or copies of a few planted by a table, into a
 *          vtkPartitionedDataSetCollection with one block per tree.
 *
 * FileName is one of:
 * - a directory: every tree file in it (`.obj`, `.csv`, `.txt`, `.mat`, `.vtp`), sorted by
 *   name; a `.csv` in it whose header starts with `file` is a placement table and skipped;
 * - a placement table: a `.csv` whose first line is a header naming the columns `file`,
 *   `x`, `y`, `z` and optionally `rotation` (degrees about the up axis, default 0) and
 *   `scale` (default 1), in any order; one tree per row;
 * - a list file (any other extension, e.g. `.list`): one tree file per line;
 * - a single tree file: a forest of one.
 * In lists and tables, paths are relative to the list's folder, `#` starts a comment and
 * blank lines are skipped.
 *
 * Tree files go to vtkXfrogReader (`.obj`: its port 0, the branches; its port 1, the
 * leaves, goes to output port 1), vtkQSMReader (`.csv`, `.txt`, `.mat`: the skeleton) or
 * vtkXMLPolyDataReader (`.vtp`: a remodelled tree, which must hold `FaceArea` and `BoneIds` and
 * pass treeremodel::ValidateRemodelledTree whole, as the CLI checks a saved tree). Each distinct
 * file is read once: the rows that plant it get shallow copies of one vtkPolyData (the
 * same points, cells and arrays), each with its own field data.
 *
 * Files of several trees (SplitTrees, default on): a QSM table with several parentless
 * cylinders (always read with vtkQSMReader's SeparateTrees) or an OBJ with several trunks
 * gives one block per tree, in the file's TreeId order. A QSM's skeleton is cut by TreeId,
 * each tree's branches and bones renumbered from 0 (with its QSM ids), as the tree's own rows
 * read alone give it. An OBJ is cut as vtkSkeletonExtractor assigns its branches to trees
 * (run once here): each tree gets its branches' faces and tables and its branches' leaves,
 * and remodels as that tree of the whole file. A `.vtp`, or a file of one tree, stays whole.
 *
 * Output port 0: block i (a vtkPartitionedDataSet named, in its metadata's
 * vtkCompositeDataSet::NAME(), after the file's stem, plus `#row` for table rows, plus
 * `#tree<k>` for tree k of a file of several) holds tree i as one vtkPolyData with field
 * `ForestTreeId` (i), `TreeSourceId` (its distinct source tree: one per file, or per tree of
 * a split file; the same in every piece), `TreeSource` (the path, plus `#tree<k>` for a
 * split tree) and, for table rows, `TreePlacement` (16 doubles, the row-major matrix
 * translate * rotate(up axis) * scale). Output port 1: the leaves, block for block; where a
 * tree has none, one empty vtkPolyData shared by every block of its source tree (its field
 * data only `TreeSourceId` and `TreeSource`), so that a large stand holds one per source.
 * The collection's field data: `ForestUpAxis` and `FailedTrees` (see docs/forests.md).
 *
 * Bad input: a missing tree file, a tree that fails to read, a row with a bad number or a
 * missing column each give a "FILE:LINE: message" in `FailedTrees` and a warning; the
 * tree's block stays, with no partition, and the rest of the forest loads. With Strict,
 * any of these is an error: RequestData returns 0 and both outputs are empty. A forest of
 * which no tree loaded (every one failed) is an error even without Strict, each failure
 * and the forest named; a piece of several is not (the other pieces may hold trees). A
 * FileName that cannot be read at all is always an error.
 *
 * Pieces: a request for piece p of N plants only blocks [p*T/N, (p+1)*T/N) of the T trees
 * (after the split); the others stay with zero partitions, so every piece has the same blocks
 * and `mpiexec -np N pvbatch` remodels each tree once. To count the trees, SplitTrees reads
 * every `.obj` and QSM file in the first update (the reads, not the remodels, are repeated
 * across processes); the counts are kept, by each file's path, size and modification time,
 * so a reader asked for several pieces in turn reads such a file again only in the pieces
 * that hold its trees. Progress runs over the files counted, then the trees planted.
 *
 * @sa vtkTreeRemodeler vtkXfrogReader vtkQSMReader
 */
#ifndef vtkTreeForestReader_h
#define vtkTreeForestReader_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPartitionedDataSetCollectionAlgorithm.h"

#include <map>    // for the tree counts
#include <string> // for std::string
#include <vector> // for std::vector

class TREEREMODELFILTERS_EXPORT vtkTreeForestReader
  : public vtkPartitionedDataSetCollectionAlgorithm
{
public:
  static vtkTreeForestReader* New();
  vtkTypeMacro(vtkTreeForestReader, vtkPartitionedDataSetCollectionAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The directory, list file, placement table or tree file. Default: none.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /**
   * The axis (0, 1, 2: x, y, z) a table's rotation turns about, written to `ForestUpAxis`.
   * Default: 1 (y), the up axis of Xfrog's OBJ export and of treeremodel::GenerateTree.
   */
  vtkSetClampMacro(UpAxis, int, 0, 2);
  vtkGetMacro(UpAxis, int);
  ///@}

  ///@{
  /**
   * For consumers that do not know forests: each placed tree's points (and active point
   * normals) are transformed by its TreePlacement into a deep copy of its own, and
   * TreePlacement is dropped. Only the drawn geometry moves (not the section tables or the
   * bone tables), so leave it off for a forest that is remodelled or animated. Default: off.
   */
  vtkSetMacro(ApplyPlacement, bool);
  vtkGetMacro(ApplyPlacement, bool);
  vtkBooleanMacro(ApplyPlacement, bool);
  ///@}

  ///@{
  /**
   * A file of several trees gives one block per tree (see the class doc): a QSM table with
   * several parentless cylinders, an OBJ with several trunks. Off: one block per file, its
   * trees told apart by `TreeId`. Default: on.
   */
  vtkSetMacro(SplitTrees, bool);
  vtkGetMacro(SplitTrees, bool);
  vtkBooleanMacro(SplitTrees, bool);
  ///@}

  ///@{
  /// Any failed tree fails the whole read (see the class doc). Default: off.
  vtkSetMacro(Strict, bool);
  vtkGetMacro(Strict, bool);
  vtkBooleanMacro(Strict, bool);
  ///@}

  /// True when `path` is a forest rather than one tree file: a directory, a placement
  /// table or a list file (what FileName tells apart, see the class doc).
  static bool IsForest(const char* path);

  /// The leaves (output port 1).
  vtkPartitionedDataSetCollection* GetLeavesOutput();

  /// The failures of the last read ("FILE:LINE: message"), as in `FailedTrees`.
  const std::vector<std::string>& GetFailures() const { return this->Failures; }

  ///@{
  /**
   * Of the last read: the trees (blocks) of the whole forest, all pieces; the distinct
   * source trees among the ones read (one per file, or per tree of a split file); and the
   * distinct tree files read without error. A piece of several reads every file of several
   * trees (to count them) but only its own one-tree files.
   */
  int GetNumberOfTrees() const { return this->NumberOfTrees; }
  int GetNumberOfSources() const { return this->NumberOfSources; }
  int GetNumberOfSourceFiles() const { return this->NumberOfSourceFiles; }
  ///@}

protected:
  vtkTreeForestReader();
  ~vtkTreeForestReader() override;

  int RequestInformation(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;
  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  char* FileName = nullptr;
  int UpAxis = 1;
  bool Strict = false;
  bool ApplyPlacement = false;
  bool SplitTrees = true;

private:
  vtkTreeForestReader(const vtkTreeForestReader&) = delete;
  void operator=(const vtkTreeForestReader&) = delete;

  std::vector<std::string> Failures;
  int NumberOfTrees = 0;
  int NumberOfSources = 0;
  int NumberOfSourceFiles = 0;
  // Trees per file of several, by path, size and modification time (see Pieces).
  std::map<std::string, int> TreeCounts;
};

#endif
