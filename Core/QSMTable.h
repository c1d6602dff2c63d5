// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file QSMTable.h
 * @brief Reads quantitative structure models (QSM cylinder tables) of laser-scanned trees (no VTK).
 *
 * A QSM is one fitted cylinder per row, with the id of its parent cylinder. The formats:
 * - SimpleForest and rTwig CSV: a header naming `ID, parentID, startX..endZ, radius, length,
 *   ..., branchOrder, ..., branchID`; ids from 0, parent -1 for the root.
 * - aRchi CSV: a header naming `startX..endZ, cyl_ID, parent_ID, extension_ID, radius_cyl,
 *   length, ..., axis_ID, ..., branching_order`; the root's parent is 0 (or -1).
 * - TreeQSM's text export: no header, tab- or space-separated, one cylinder a line: radius,
 *   length, start x y z, axis x y z, parent, extension, branch, branch order, position in
 *   branch, then added (TreeQSM 2.0, 14 columns) or mad, SurfCov, added, UnmodRadius
 *   (TreeQSM 2.4, 16-17 columns); at least the first 10. The id is the 1-based row number, 0
 *   means none.
 * - Any other delimited table, with its columns named by `QSMReadOptions::Columns`.
 *
 * Decisions:
 * - Told apart by the header: a first line with a field that is not a number is a header;
 *   its names are matched case-insensitively against the aliases of each role (see
 *   QSMColumnAliases in the .cxx). A headerless table of 10 or more columns is TreeQSM's.
 * - Delimiter: the first line's comma, else semicolon, else tab, else runs of blanks.
 * - Geometry: start and end, or start, axis and length (the axis is normalised). With both,
 *   the end wins. Blank lines and lines starting with '#' are skipped.
 * - Missing values: an empty field, `NA` or `NaN`. A missing radius is allowed (the skeleton
 *   fills it, see QSMSkeleton.h); anything else missing is an error. A missing parent is the
 *   root, as are -1 and, when no cylinder has id 0, 0.
 * - Errors name the file, the line and, once it is known, the cylinder id:
 *   `<file>:<line>: cylinder <id>: <what>`. Non-positive or non-finite radii and lengths,
 *   coordinates, radii or lengths beyond +-1e30 (the mesh and the GPU work in float),
 *   non-finite coordinates, duplicated ids and rows of the wrong width are errors here;
 *   parents that do not exist, cycles and several roots are found by BuildQSMSkeleton.
 */
#ifndef treeremodel_QSMTable_h
#define treeremodel_QSMTable_h

#include <glm/vec3.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace treeremodel
{

enum class QSMFormat
{
  Automatic,    ///< from the header (or its absence)
  SimpleForest, ///< SimpleForest / rTwig CSV
  ARchi,        ///< aRchi CSV
  TreeQSMText,  ///< TreeQSM's headerless text export
  Named,        ///< a header whose columns QSMReadOptions::Columns names
  TreeQSMMat    ///< TreeQSM's own .mat file (QSMMatFile.h; never detected from text)
};

/// The columns of a QSM table: first the roles the reader matches in a file (Id to Added, in
/// the order QSMReadOptions::Columns lists them), then the other values the generator writes
/// (QSMGenerator's formats). Unscoped, for indexing, in a namespace of its own.
namespace qsm
{
enum Column : int
{
  Id,
  Parent,
  StartX,
  StartY,
  StartZ,
  EndX,
  EndY,
  EndZ,
  AxisX,
  AxisY,
  AxisZ,
  Length,
  Radius,
  Branch,      ///< the file's branch id
  BranchOrder, ///< the branch's level
  Extension,
  Added,
  // written only
  Volume,
  GrowthLength,
  PointDistance, ///< a perfect fit's average point distance
  BranchNumber,  ///< the branch index from 1
  ParentBranch,
  ReverseOrder,
  PositionInBranch, ///< from 1
  Zero,
  One
};
/// The reader's roles: Id .. Added.
constexpr int NumberOfRoles = Added + 1;
}

/// The format's name as `info` prints it ("SimpleForest/rTwig CSV", ...).
const char* QSMFormatName(QSMFormat format);

struct QSMCylinder
{
  long long Id = 0;
  long long Parent = -1; ///< -1: none (the file's "none" value is translated)
  glm::dvec3 Start{ 0.0 }, End{ 0.0 };
  double Radius = 0.0;      ///< NaN when the file has none for this cylinder
  long long Branch = -1;    ///< the file's branch id, -1 when absent
  int BranchOrder = -1;     ///< the file's branch order, -1 when absent
  long long Extension = -1; ///< TreeQSM/aRchi: the next cylinder of the branch, -1 if none
  bool Added = false;       ///< TreeQSM: a gap-filling cylinder
  std::size_t Line = 0;     ///< 1-based line in the file
};

struct QSMTable
{
  std::string FileName;
  QSMFormat Format = QSMFormat::Automatic;
  std::vector<QSMCylinder> Cylinders; ///< in file order
  bool HasBranches = false;           ///< a branch id column was read
  bool HasOrders = false;             ///< a branch order column was read
  bool HasExtensions = false;         ///< an extension column was read
  std::size_t MissingRadii = 0;
  std::vector<std::string> Warnings;
};

struct QSMReadOptions
{
  QSMFormat Format = QSMFormat::Automatic;
  /// Names the columns of any other table: `role=header name` pairs, comma-separated, e.g.
  /// "id=cyl,parent=par,startX=x0,startY=y0,startZ=z0,endX=x1,endY=y1,endZ=z1,radius=r".
  /// A value that is a number is a 1-based column index (for tables without a header).
  /// Roles: id parent startX startY startZ endX endY endZ axisX axisY axisZ length radius
  /// branch branchOrder extension added. Unnamed roles keep their automatic match.
  std::string Columns;
};

/// Parses a whole table held in memory; `fileName` only labels messages.
bool ParseQSMBuffer(const char* data,
  std::size_t size,
  const std::string& fileName,
  const QSMReadOptions& options,
  QSMTable& table,
  std::string& error);

/// The whole of a regular file into `bytes`: only a regular file is opened (a FIFO or a
/// device would block or never end); `error` names the file. The QSM readers' first step.
bool ReadWholeRegularFile(const std::string& fileName, std::string& bytes, std::string& error);

/// Reads a file: only a regular file is opened (a FIFO or a device would block or never end).
bool ReadQSMFile(const std::string& fileName,
  const QSMReadOptions& options,
  QSMTable& table,
  std::string& error);

} // namespace treeremodel
#endif
