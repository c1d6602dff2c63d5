// SPDX-License-Identifier: BSD-3-Clause
/**
 * @brief TreeQSM's own file: a MATLAB .mat holding the QSM struct (no VTK; libmatio).
 *
 * TreeQSM (2.3, 2.4) saves its models with MATLAB's `save`: a struct `QSM` (1 x N: one
 * struct per model, N alternatives of the same tree) whose field `cylinder` holds one row per
 * cylinder in fields `radius`, `length`, `start` (n x 3), `axis` (n x 3, unit), `parent`,
 * `extension` (1-based, 0: none), `branch`, `BranchOrder`, `PositionInBranch`, `added`,
 * in whatever numeric class TreeQSM chose (double, single, uint8..uint32, logical). TreeQSM
 * 2.0 saved plain variables instead: `Rad`, `Len`, `Sta`, `Axe`, `CPar`, `CExt` and `BoC`
 * (branch, order, position per cylinder). Both, in MAT 5, compressed 7 and HDF5-based 7.3
 * files, become the same QSMTable as TreeQSM's text export of that model: the cylinders in
 * row order, with row numbers where the text export has line numbers (so an error names
 * "tree.mat:17:" for the 17th cylinder), and the same checks.
 */
#ifndef TreeRemodel_QSMMatFile_h
#define TreeRemodel_QSMMatFile_h

#include "QSMTable.h"

#include <string>

namespace treeremodel
{
/// Whether the file is a MATLAB .mat (by its name: the first test the readers make).
bool IsQSMMatFileName(const std::string& fileName);

/// Reads the first model of a TreeQSM .mat (see above); `table.Format` is
/// QSMFormat::TreeQSMMat. A file with several models reads the first, with a warning.
bool ReadQSMMatFile(const std::string& fileName, QSMTable& table, std::string& error);

/// Writes `table` as TreeQSM 2.4 saves a model: a 1 x 1 struct `QSM` whose `cylinder` holds
/// radius, length, start, axis (double), parent and extension (uint32, 1-based row numbers,
/// 0: none), and, where the table has them, branch (uint32), BranchOrder (uint8) and added
/// (logical). MAT 5 (zlib-compressed, MATLAB's `-v7`) or, with `hdf5`, MAT 7.3. The
/// generator's files and the tests' come from here. Writes to `path` directly: callers that
/// must not leave a half-written file write to a temporary name and rename it.
bool WriteQSMMatFile(const QSMTable& table, const std::string& path, bool hdf5, std::string& error);

} // namespace treeremodel
#endif
