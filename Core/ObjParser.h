// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file ObjParser.h
 * @brief Fast, strict Wavefront OBJ parser (plain C++, no VTK).
 *
 * The file is memory-mapped and split at line boundaries into chunks that are
 * parsed in parallel (numbers with fast_float); chunks are then stitched in
 * order so relative indices, groups and smoothing state match a sequential
 * read. Every error names the file and the 1-based line.
 */
#ifndef treeremodel_ObjParser_h
#define treeremodel_ObjParser_h

#include "LargeAllocation.h"

#include <cstdint>
#include <string>
#include <vector>

namespace treeremodel
{
class WorkControl;

/// Raw geometry of an OBJ file, in file order. Indices are 0-based and already
/// resolved (negative/relative indices turned absolute) and range-checked.
struct ObjMesh
{
  // LargeVector: buffers that can be handed to VTK without a copy.
  LargeVector<float> Positions;               ///< xyz per `v`
  std::size_t NumTexCoords = 0;               ///< number of `vt` (validated, not kept)
  std::size_t NumNormals = 0;                 ///< number of `vn` (validated, not kept)
  LargeVector<std::int64_t> FaceOffsets{ 0 }; ///< size NumFaces()+1, into FaceVertices
  LargeVector<std::int32_t> FaceVertices;     ///< position index per face corner
  LargeVector<std::int32_t> FaceGroup;        ///< per face: index into GroupNames
  LargeVector<std::int32_t> FaceSmoothing;    ///< per face: `s` group number, 0 = off
  LargeVector<std::int64_t> FaceLine;         ///< per face: 1-based line of its `f`
  /// Names from `g` (or `o` when a file uses no `g`); index 0 is "default" for faces
  /// before any group statement (and for a bare `g`). Names with several words keep
  /// the first word. Repeated names share one index. In a file with at least one
  /// `g`, `o` statements are ignored.
  std::vector<std::string> GroupNames;
  /// `l`, `p` and free-form (curve/surface) statements, which are skipped.
  std::size_t NumSkippedStatements = 0;

  std::size_t NumPoints() const { return Positions.size() / 3; }
  std::size_t NumFaces() const { return FaceOffsets.size() - 1; }
};

struct ObjParseOptions
{
  int NumThreads = 0; ///< 0: DefaultThreadCount() (Core/ThreadCount.h)
  /// Optional progress and abort (Core/ParallelFor.h); aborted: the parse fails with
  /// "<path>: aborted". Default none.
  WorkControl* Control = nullptr;
};

/// Parse `path`. On failure returns false and sets `error` to
/// "<path>:<line>: <what>" (or "<path>: <what>" for file-level problems);
/// `mesh` is then left empty.
bool ParseObjFile(const std::string& path,
  ObjMesh& mesh,
  std::string& error,
  const ObjParseOptions& options = {});

/// Same, from memory (used by tests and fuzzers); `name` is used in messages.
bool ParseObjBuffer(const char* data,
  std::size_t size,
  const std::string& name,
  ObjMesh& mesh,
  std::string& error,
  const ObjParseOptions& options = {});

} // namespace treeremodel
#endif
