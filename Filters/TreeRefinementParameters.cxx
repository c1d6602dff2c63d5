// SPDX-License-Identifier: BSD-3-Clause
#include "TreeRefinementParameters.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkPointData.h"

#include "TreeRefinementMath.h"

#include <sstream>

namespace treeremodel
{

bool DisplacementMapFromImage(vtkImageData* image, refine::DisplacementMap& map, std::string& error)
{
  int dims[3];
  image->GetDimensions(dims);
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  if (!scalars || dims[0] < 1 || dims[1] < 1 ||
    scalars->GetNumberOfTuples() < static_cast<vtkIdType>(dims[0]) * dims[1])
  {
    std::ostringstream why;
    why << "DisplacementMap has no scalars for its " << dims[0] << " x " << dims[1] << " points";
    error = why.str();
    return false;
  }
  const bool integral = scalars->GetDataType() != VTK_FLOAT && scalars->GetDataType() != VTK_DOUBLE;
  const double lo = integral ? scalars->GetDataTypeMin() : 0.0;
  const double span = integral ? scalars->GetDataTypeMax() - lo : 1.0;
  map.Width = dims[0];
  map.Height = dims[1];
  map.Values.resize(static_cast<std::size_t>(dims[0]) * dims[1]);
  for (std::size_t i = 0; i < map.Values.size(); ++i)
  {
    map.Values[i] =
      static_cast<float>((scalars->GetComponent(static_cast<vtkIdType>(i), 0) - lo) / span);
  }
  return true;
}

void PrintRefinementParameters(ostream& os, vtkIndent indent, const refine::Parameters& p)
{
  os << indent << "MaxTessellationLevel: " << p.MaxTessellationLevel << "\n";
  os << indent << "MaxTessellationDistance: " << p.MaxTessellationDistance << "\n";
  os << indent << "TessellationStartDistance: " << p.TessellationStartDistance << "\n";
  os << indent << "LevelFalloff: " << p.LevelFalloff << "\n";
  for (const auto& cull : p.LevelCullDistances)
  {
    os << indent << "LevelCullDistance[" << cull.first << "]: " << cull.second << "\n";
  }
  os << indent << "WidthMode: "
     << (p.WidthMode == refine::Parameters::WidthExpression1 ? "Expression1" : "BaseMesh") << "\n";
  os << indent << "MinimumWidthFraction: " << p.MinimumWidthFraction << "\n";
  os << indent << "JunctionFalloff: " << p.JunctionFalloff << "\n";
  os << indent << "ChildWeightExponent: " << p.ChildWeightExponent << "\n";
  os << indent << "RoundingLevel: " << p.RoundingLevel << "\n";
  os << indent << "DisplacementScale: " << p.DisplacementScale << "\n";
  os << indent << "DisplacementLevel: " << p.DisplacementLevel << "\n";
  os << indent << "DisplacementBandLimit: " << p.DisplacementBandLimit << "\n";
}

} // namespace treeremodel
