// SPDX-License-Identifier: BSD-3-Clause
// The tessellation mapper's command-line options, shared by `tree-remodel render`/`animate`
// (with the CLI's level-of-detail defaults) and `tree-viewer` (on top of the mapper's own
// defaults): --max-level, --max-distance, --start-distance, --cull LEVEL=D (repeatable,
// joined by commas), --no-cull, --no-tessellation, --displacement; distances in world units or
// `Nd` for N bounding diagonals; and the leaves' level of detail: --leaf-thinning D (where
// thinning starts), --no-leaf-thinning.
#ifndef TreeMapperOptions_h
#define TreeMapperOptions_h

#include "TreeArrayNames.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkPolyData.h"
#include "vtkTreeLeafMapper.h"
#include "vtkTreeTessellationMapper.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <istream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace treerender
{
/// A whole finite number (no trailing text).
inline bool ParseMapperNumber(const std::string& text, double& value)
{
  std::istringstream in(text);
  in >> value;
  return !text.empty() && in && in.peek() == std::char_traits<char>::eof() && std::isfinite(value);
}

/// The mapper options, on top of each program's own.
inline const std::vector<std::string> MapperOptions = { "--max-level",
  "--max-distance",
  "--start-distance",
  "--cull",
  "--displacement",
  "--leaf-thinning" };
inline const std::vector<std::string> MapperFlags = { "--no-cull",
  "--no-tessellation",
  "--no-leaf-thinning" };

/// The CLI's default start of leaf thinning, in bounding diagonals: from there on the leaves
/// become fewer, larger cards (vtkTreeLeafMapper), before the twigs and their leaves are
/// culled at 2 diagonals.
constexpr double DefaultLeafThinningDiagonals = 1.0;

/// A distance in world units, or `Nd` for N bounding diagonals.
inline bool ParseDistance(const std::string& text, double diagonal, double& value)
{
  const bool diagonals = !text.empty() && (text.back() == 'd' || text.back() == 'D');
  if (!ParseMapperNumber(diagonals ? text.substr(0, text.size() - 1) : text, value) || value < 0.0)
  {
    return false;
  }
  value *= diagonals ? diagonal : 1.0;
  return true;
}

/// Sets the tessellation mapper from the options (keys "--max-level" ... as given on the
/// command line). With `paperDefaults`, what no option sets is the CLI's level of detail:
/// the paper's set-up (Figure 4, docs/benchmarks.md Table 1): maximum level 64, level
/// fall-off 0.6, the tree's lowest level culled beyond 2 bounding diagonals and the next
/// beyond 3. --cull LEVEL=DISTANCE replaces the default culls, --no-cull drops them all.
/// `parameters` gets what is in force.
inline bool ApplyMapperOptions(std::map<std::string, std::string> options,
  bool paperDefaults,
  vtkTreeTessellationMapper* mapper,
  vtkPolyData* mesh,
  double diagonal,
  nlohmann::json& parameters,
  std::string& error)
{
  double value = 0.0;
  if (paperDefaults)
  {
    mapper->SetMaxTessellationLevel(64.0);
    mapper->SetLevelFalloff(0.6);
  }
  if (options.count("--max-level"))
  {
    if (!ParseMapperNumber(options["--max-level"], value) || value < 1.0 || value > 64.0)
    {
      error = "--max-level needs a level from 1 to 64, got '" + options["--max-level"] + "'";
      return false;
    }
    mapper->SetMaxTessellationLevel(value);
  }
  for (const char* option : { "--max-distance", "--start-distance" })
  {
    if (options.count(option))
    {
      if (!ParseDistance(options[option], diagonal, value) || value <= 0.0)
      {
        error = std::string(option) + " needs a positive distance (world units, or Nd for N " +
          "bounding diagonals), got '" + options[option] + "'";
        return false;
      }
      option == std::string("--max-distance") ? mapper->SetMaxTessellationDistance(value)
                                              : mapper->SetTessellationStartDistance(value);
    }
  }
  if (options.count("--displacement"))
  {
    if (!ParseMapperNumber(options["--displacement"], value) || std::fabs(value) > 100.0)
    {
      error =
        "--displacement needs a scale from -100 to 100, got '" + options["--displacement"] + "'";
      return false;
    }
    mapper->SetDisplacementScale(value);
  }
  if (options.count("--no-tessellation"))
  {
    mapper->SetTessellation(false);
  }
  if (options.count("--cull") && options.count("--no-cull"))
  {
    error = "--cull and --no-cull exclude each other";
    return false;
  }
  if (options.count("--cull") || options.count("--no-cull"))
  {
    mapper->RemoveAllLevelCullDistances();
  }
  if (options.count("--cull"))
  {
    std::istringstream list(options["--cull"]);
    for (std::string entry; std::getline(list, entry, ',');)
    {
      const auto equals = entry.find('=');
      double level = 0.0;
      if (equals == std::string::npos || !ParseMapperNumber(entry.substr(0, equals), level) ||
        level < 0.0 || level > 65535.0 || level != std::floor(level) ||
        !ParseDistance(entry.substr(equals + 1), diagonal, value) || value <= 0.0)
      {
        error = "--cull needs LEVEL=DISTANCE (a distance in world units, or Nd for N bounding "
                "diagonals), got '" +
          entry + "'";
        return false;
      }
      mapper->SetLevelCullDistance(static_cast<int>(level), value);
    }
  }
  else if (paperDefaults && !options.count("--no-cull"))
  {
    vtkDataArray* levels = mesh->GetFieldData()->GetArray(treeremodel::arrays::BoneLevel);
    const int lowest =
      levels && levels->GetNumberOfTuples() > 0 ? static_cast<int>(levels->GetRange(0)[1]) : 0;
    if (lowest >= 1)
    {
      mapper->SetLevelCullDistance(lowest, 2.0 * diagonal);
    }
    if (lowest >= 2)
    {
      mapper->SetLevelCullDistance(lowest - 1, 3.0 * diagonal);
    }
  }
  parameters["max_level"] = mapper->GetMaxTessellationLevel();
  parameters["level_falloff"] = mapper->GetLevelFalloff();
  parameters["max_distance"] = mapper->GetMaxTessellationDistance();
  parameters["start_distance"] = mapper->GetTessellationStartDistance();
  parameters["displacement"] = mapper->GetDisplacementScale();
  parameters["tessellation"] = mapper->GetTessellation();
  nlohmann::json cull = nlohmann::json::object();
  for (int level = 0; level < 64; ++level)
  {
    if (mapper->GetLevelCullDistance(level) > 0.0)
    {
      cull[std::to_string(level)] = mapper->GetLevelCullDistance(level);
    }
  }
  parameters["cull"] = cull;
  return true;
}
/// Sets the leaf mapper's level of detail from the options: the bark's culls (leaves go
/// with their twigs; none when the bark is not tessellated), and thinning from
/// --leaf-thinning D (world units or Nd), or with `cliDefaults` from
/// DefaultLeafThinningDiagonals; --no-leaf-thinning turns it off. `parameters` gets
/// `leaf_thinning_start` (0: off).
inline bool ApplyLeafOptions(std::map<std::string, std::string> options,
  bool cliDefaults,
  vtkTreeLeafMapper* leaves,
  vtkTreeTessellationMapper* bark,
  double diagonal,
  nlohmann::json& parameters,
  std::string& error)
{
  if (options.count("--leaf-thinning") && options.count("--no-leaf-thinning"))
  {
    error = "--leaf-thinning and --no-leaf-thinning exclude each other";
    return false;
  }
  double start = cliDefaults ? DefaultLeafThinningDiagonals * diagonal : 0.0;
  if (options.count("--leaf-thinning") &&
    (!ParseDistance(options["--leaf-thinning"], diagonal, start) || start <= 0.0))
  {
    error = "--leaf-thinning needs a positive distance (world units, or Nd for N bounding "
            "diagonals), got '" +
      options["--leaf-thinning"] + "'";
    return false;
  }
  if (options.count("--no-leaf-thinning"))
  {
    start = 0.0;
  }
  parameters["leaf_thinning_start"] = start;
  if (leaves)
  {
    leaves->SetThinningStartDistance(start);
    if (bark && bark->GetTessellation())
    {
      leaves->CopyLevelCullDistances(bark);
    }
    else
    {
      leaves->RemoveAllLevelCullDistances();
    }
  }
  return true;
}
} // namespace treerender

#endif
