// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeRefinement.h"

#include "vtkAbstractArray.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include "SkeletonArrays.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"
#include "TreeFaceBones.h"
#include "TreeRefinement.h"
#include "TreeWorkControl.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

vtkStandardNewMacro(vtkTreeRefinement);

vtkTreeRefinement::vtkTreeRefinement() = default;

vtkTreeRefinement::~vtkTreeRefinement()
{
  this->SetDisplacementMap(nullptr);
}

void vtkTreeRefinement::SetDisplacementMap(vtkImageData* image)
{
  vtkSetObjectBodyMacro(DisplacementMap, vtkImageData, image);
}

int vtkTreeRefinement::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  this->NumberOfGeneratedTriangles = 0;
  if (!input || input->GetNumberOfPoints() == 0)
  {
    return 1;
  }
  // A saved tree is hostile input: nothing below follows an index that this has not checked.
  std::string invalid;
  if (!treeremodel::ValidateRemodelledTree(input,
        treeremodel::TreePoints | treeremodel::TreeTriangles | treeremodel::TreeAttributeSizes |
          treeremodel::TreeFaceBones | treeremodel::TreeBoneShape |
          treeremodel::TreeTextureCoordinates | treeremodel::TreeBonePose,
        invalid))
  {
    vtkErrorMacro(<< "Invalid input: " << invalid << ".");
    output->Initialize();
    return 0;
  }
  vtkCellArray* polys = input->GetPolys();
  if (!polys || polys->GetNumberOfCells() == 0)
  {
    vtkErrorMacro(<< "Input must consist of triangles only.");
    output->Initialize();
    return 0;
  }

  // Progress: the refinement itself is most of the work (0.1-0.8, reported by the core); an
  // abort, there or between the steps, fails with the output empty.
  auto aborted = [this, output](double progress)
  {
    this->UpdateProgress(progress);
    return treeremodel::ReportAborted(this, "refinement", output);
  };
  treeremodel::RefinementInput in;
  if (!this->GatherInput(input, in))
  {
    output->Initialize();
    return 0;
  }
  treeremodel::RefinementParameters p(this->Parameters);
  if (!this->PrepareParameters(in, p))
  {
    output->Initialize();
    return 0;
  }
  if (aborted(0.1))
  {
    return 0;
  }
  treeremodel::WorkControl control = treeremodel::AlgorithmWorkControl(this, 0.1, 0.8);
  const treeremodel::RefinementResult r =
    treeremodel::RefineTree(in, p, static_cast<unsigned>(this->NumberOfThreads), &control);
  if (!r.Error.empty())
  {
    vtkErrorMacro(<< "Cannot refine the input: " << r.Error << ".");
    output->Initialize();
    return 0;
  }
  if (aborted(0.8))
  {
    return 0;
  }
  this->WriteMesh(r, input->GetCellData(), output);
  if (this->SkinnedOutput)
  {
    this->AddSkin(in, r, input->GetFieldData(), output);
  }
  this->NumberOfGeneratedTriangles = static_cast<vtkIdType>(r.Triangles.size());
  this->UpdateProgress(1.0);
  return 1;
}

// The same float tables the mapper uploads, and the pose the mapper would draw
// (vtkWindAnimator's or the user's own).
bool vtkTreeRefinement::GatherInput(vtkPolyData* input, treeremodel::RefinementInput& in)
{
  if (!vtkTreeRefinement::GatherMesh(input, in))
  {
    vtkErrorMacro(<< "Cannot list the faces' bones of the input.");
    return false;
  }
  return this->GatherBones(input->GetFieldData(), in);
}

// Points, texture coordinates, triangles and the per-face arrays and bone lists.
bool vtkTreeRefinement::GatherMesh(vtkPolyData* input, treeremodel::RefinementInput& in)
{
  vtkCellArray* polys = input->GetPolys();
  const vtkIdType numFaces = polys->GetNumberOfCells();
  vtkCellData* cd = input->GetCellData();
  vtkDataArray* area = cd->GetArray(treeremodel::arrays::FaceArea);
  vtkDataArray* level = cd->GetArray(treeremodel::arrays::Level);
  // stored, or derived from the validated point bones
  const treeremodel::FaceBoneArrays lists = treeremodel::FaceBonesOf(input);
  vtkDataArray* offset = lists.Offset;
  vtkDataArray* count = lists.Count;
  vtkDataArray* faceBones = lists.Bones;
  vtkDataArray* faceWeights = lists.Weights;
  if (!lists)
  {
    return false;
  }

  const vtkIdType numPoints = input->GetNumberOfPoints();
  in.Points.resize(static_cast<std::size_t>(numPoints));
  for (vtkIdType i = 0; i < numPoints; ++i)
  {
    double p[3];
    input->GetPoint(i, p);
    in.Points[static_cast<std::size_t>(i)] = glm::vec3(glm::dvec3(p[0], p[1], p[2]));
  }
  vtkDataArray* tcoords = input->GetPointData()->GetTCoords();
  if (!tcoords)
  {
    tcoords = input->GetPointData()->GetArray(treeremodel::arrays::TextureCoordinates);
  }
  if (tcoords && tcoords->GetNumberOfComponents() >= 2)
  {
    in.TCoords.resize(static_cast<std::size_t>(numPoints));
    for (vtkIdType i = 0; i < numPoints; ++i)
    {
      in.TCoords[static_cast<std::size_t>(i)] =
        glm::vec2(static_cast<float>(tcoords->GetComponent(i, 0)),
          static_cast<float>(tcoords->GetComponent(i, 1)));
    }
  }
  in.Faces.reserve(static_cast<std::size_t>(numFaces));
  {
    vtkIdType npts;
    const vtkIdType* pts;
    for (polys->InitTraversal(); polys->GetNextCell(npts, pts);)
    {
      in.Faces.push_back({ { pts[0], pts[1], pts[2] } });
    }
  }
  // TreeFaceBones (RequestData's check): Level, FaceBoneOffset, FaceBoneCount and FaceBones
  // are integers in range, so these casts are defined
  for (vtkIdType f = 0; f < numFaces; ++f)
  {
    in.FaceArea.push_back(static_cast<float>(area->GetComponent(f, 0)));
    in.FaceLevel.push_back(static_cast<int>(level->GetComponent(f, 0)));
    in.FaceBoneOffset.push_back(static_cast<int>(offset->GetComponent(f, 0)));
    in.FaceBoneCount.push_back(static_cast<int>(count->GetComponent(f, 0)));
  }
  for (vtkIdType e = 0; e < faceBones->GetNumberOfTuples(); ++e)
  {
    in.FaceBones.push_back(static_cast<int>(faceBones->GetComponent(e, 0)));
  }
  for (vtkIdType e = 0; e < faceWeights->GetNumberOfTuples(); ++e)
  {
    in.FaceBoneWeights.emplace_back(static_cast<float>(faceWeights->GetComponent(e, 0)),
      static_cast<float>(faceWeights->GetComponent(e, 1)),
      static_cast<float>(faceWeights->GetComponent(e, 2)));
  }
  return true;
}

// The bone table and the poses; false (reported) where the poses do not fit.
bool vtkTreeRefinement::GatherBones(vtkFieldData* fd, treeremodel::RefinementInput& in)
{
  auto field = [fd](const char* name) { return fd->GetArray(name); };
  vtkDataArray* start = field(treeremodel::arrays::BoneStart);
  vtkDataArray* end = field(treeremodel::arrays::BoneEnd);
  vtkDataArray* arc = field(treeremodel::arrays::BoneArcLength);
  vtkDataArray* boneLevel = field(treeremodel::arrays::BoneLevel);
  vtkDataArray* branchLength = field(treeremodel::arrays::BoneBranchLength);
  vtkDataArray* rootWidth = field(treeremodel::arrays::BoneBranchRootWidth);
  auto vec3 = [](vtkDataArray* a, vtkIdType i)
  {
    return glm::vec3(static_cast<float>(a->GetComponent(i, 0)),
      static_cast<float>(a->GetComponent(i, 1)),
      static_cast<float>(a->GetComponent(i, 2)));
  };
  for (vtkIdType b = 0; b < start->GetNumberOfTuples(); ++b)
  {
    in.BoneStart.push_back(vec3(start, b));
  }
  for (vtkIdType b = 0; b < end->GetNumberOfTuples(); ++b)
  {
    in.BoneEnd.push_back(vec3(end, b));
  }
  for (vtkIdType b = 0; b < arc->GetNumberOfTuples(); ++b)
  {
    in.BoneArcLength.emplace_back(
      static_cast<float>(arc->GetComponent(b, 0)), static_cast<float>(arc->GetComponent(b, 1)));
  }
  for (vtkIdType b = 0; b < boneLevel->GetNumberOfTuples(); ++b)
  {
    in.BoneLevel.push_back(static_cast<float>(boneLevel->GetComponent(b, 0)));
  }
  for (vtkIdType b = 0; b < branchLength->GetNumberOfTuples(); ++b)
  {
    in.BoneBranchLength.push_back(static_cast<float>(branchLength->GetComponent(b, 0)));
  }
  for (vtkIdType b = 0; b < rootWidth->GetNumberOfTuples(); ++b)
  {
    in.BoneBranchRootWidth.push_back(static_cast<float>(rootWidth->GetComponent(b, 0)));
  }
  if (vtkDataArray* pose = field(treeremodel::arrays::BonePose))
  {
    std::string error;
    if (!treeremodel::BonePosesFromArray(pose, in.BoneStart.size(), in.BonePoses, error))
    {
      vtkErrorMacro(<< "Input's " << error << ".");
      return false;
    }
  }
  return true;
}

// The camera and the displacement map; the map must be sampleable at the input's
// texture coordinates.
bool vtkTreeRefinement::PrepareParameters(const treeremodel::RefinementInput& in,
  treeremodel::RefinementParameters& p)
{
  p.CameraPosition =
    glm::dvec3(this->CameraPosition[0], this->CameraPosition[1], this->CameraPosition[2]);
  std::string error;
  if (this->DisplacementMap &&
    !treeremodel::DisplacementMapFromImage(this->DisplacementMap, p.Displacement, error))
  {
    vtkErrorMacro(<< error << "; using the built-in bark map.");
  }

  // The map is sampled at uv (a seam adds 1) times its size, in int texels (the built-in
  // map: 256): that must fit an int.
  const double mapSize = p.Displacement.Values.empty()
    ? 256.0
    : static_cast<double>(std::max(p.Displacement.Width, p.Displacement.Height));
  double maxUV = 0.0;
  for (const glm::vec2& uv : in.TCoords)
  {
    maxUV = std::max(
      { maxUV, std::fabs(static_cast<double>(uv.x)), std::fabs(static_cast<double>(uv.y)) });
  }
  if ((maxUV + 2.0) * mapSize >= 1073741824.0)
  {
    vtkErrorMacro(<< "Texture coordinates up to " << maxUV << " with a displacement map of "
                  << mapSize << " texels across: the map cannot be sampled there.");
    return false;
  }
  return true;
}

// The refined triangles, their points and normals, the base face of each (SourceFaceId)
// and the base face's Level, BranchId and TreeId, for colouring and culling downstream.
void vtkTreeRefinement::WriteMesh(const treeremodel::RefinementResult& r,
  vtkCellData* cd,
  vtkPolyData* output)
{
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(static_cast<vtkIdType>(r.Points.size()));
  vtkNew<vtkFloatArray> normals;
  normals->SetName(treeremodel::arrays::Normals);
  normals->SetNumberOfComponents(3);
  normals->SetNumberOfTuples(static_cast<vtkIdType>(r.Points.size()));
  for (std::size_t i = 0; i < r.Points.size(); ++i)
  {
    const auto id = static_cast<vtkIdType>(i);
    points->SetPoint(id, r.Points[i].x, r.Points[i].y, r.Points[i].z);
    normals->SetTypedTuple(id, &r.Normals[i].x);
  }
  const auto numTriangles = static_cast<vtkIdType>(r.Triangles.size());
  vtkNew<vtkIdTypeArray> connectivity;
  connectivity->SetNumberOfValues(3 * numTriangles);
  vtkNew<vtkIdTypeArray> offsets;
  offsets->SetNumberOfValues(numTriangles + 1);
  vtkNew<vtkIdTypeArray> source;
  source->SetName(treeremodel::arrays::SourceFaceId);
  source->SetNumberOfValues(numTriangles);
  for (vtkIdType t = 0; t < numTriangles; ++t)
  {
    for (int k = 0; k < 3; ++k)
    {
      connectivity->SetValue(
        3 * t + k, static_cast<vtkIdType>(r.Triangles[static_cast<std::size_t>(t)][k]));
    }
    offsets->SetValue(t, 3 * t);
    source->SetValue(t, static_cast<vtkIdType>(r.SourceFace[static_cast<std::size_t>(t)]));
  }
  offsets->SetValue(numTriangles, 3 * numTriangles);
  vtkNew<vtkCellArray> triangles;
  triangles->SetData(offsets, connectivity);

  output->SetPoints(points);
  output->SetPolys(triangles);
  output->GetPointData()->SetNormals(normals);
  output->GetCellData()->AddArray(source);
  for (const char* name :
    { treeremodel::arrays::Level, treeremodel::arrays::BranchId, treeremodel::arrays::TreeId })
  {
    vtkDataArray* from = cd->GetArray(name);
    if (!from)
    {
      continue;
    }
    vtkNew<vtkIntArray> to;
    to->SetName(name);
    to->SetNumberOfValues(numTriangles);
    for (vtkIdType t = 0; t < numTriangles; ++t)
    {
      // BranchId and TreeId are not checked (nothing indexes with them here): not an int is -1
      int value = -1;
      treeremodel::IntFromValue(from->GetComponent(source->GetValue(t), 0), value);
      to->SetValue(t, value);
    }
    output->GetCellData()->AddArray(to);
  }
}

void vtkTreeRefinement::AddSkin(const treeremodel::RefinementInput& in,
  const treeremodel::RefinementResult& r,
  vtkFieldData* inputFields,
  vtkPolyData* output)
{
  const auto numPoints = static_cast<vtkIdType>(r.Points.size());
  vtkNew<vtkIntArray> ids;
  ids->SetName(treeremodel::arrays::BoneIds);
  ids->SetNumberOfComponents(4);
  ids->SetNumberOfTuples(numPoints);
  vtkNew<vtkFloatArray> weights;
  weights->SetName(treeremodel::arrays::BoneWeights);
  weights->SetNumberOfComponents(4);
  weights->SetNumberOfTuples(numPoints);
  vtkNew<vtkFloatArray> tcoords;
  tcoords->SetName(treeremodel::arrays::TextureCoordinates);
  tcoords->SetNumberOfComponents(2);
  tcoords->SetNumberOfTuples(numPoints);
  for (vtkIdType i = 0; i < numPoints; ++i)
  {
    const auto f = static_cast<std::size_t>(r.VertexFace[static_cast<std::size_t>(i)]);
    const glm::vec3 b = r.VertexBarycentric[static_cast<std::size_t>(i)];
    // The evaluation stage's weights at b (refine::Skin), the strongest four kept.
    std::array<std::pair<float, int>, treeremodel::MaxBonesPerFace> entry{};
    int n = 0;
    const int first = in.FaceBoneOffset[f];
    for (int k = 0; k < in.FaceBoneCount[f] && n < treeremodel::MaxBonesPerFace; ++k)
    {
      const auto e = static_cast<std::size_t>(first + k);
      const float w = std::max(glm::dot(b, in.FaceBoneWeights[e]), 0.0f);
      if (w > 0.0f)
      {
        entry[static_cast<std::size_t>(n++)] = { w, in.FaceBones[e] };
      }
    }
    std::sort(entry.begin(),
      entry.begin() + n,
      [](const std::pair<float, int>& x, const std::pair<float, int>& y)
      { return x.first > y.first || (x.first == y.first && x.second < y.second); });
    n = std::min(n, 4);
    float sum = 0.0f;
    for (int k = 0; k < n; ++k)
    {
      sum += entry[static_cast<std::size_t>(k)].first;
    }
    for (int k = 0; k < 4; ++k)
    {
      const bool used = k < n && sum > 0.0f;
      ids->SetTypedComponent(i, k, used ? entry[static_cast<std::size_t>(k)].second : -1);
      weights->SetTypedComponent(
        i, k, used ? entry[static_cast<std::size_t>(k)].first / sum : 0.0f);
    }
    glm::vec2 uv[3] = { glm::vec2(0.0f), glm::vec2(0.0f), glm::vec2(0.0f) };
    if (!in.TCoords.empty())
    {
      for (int k = 0; k < 3; ++k)
      {
        uv[k] = in.TCoords[static_cast<std::size_t>(in.Faces[f][static_cast<std::size_t>(k)])];
      }
      treeremodel::refine::FixSeam(uv);
    }
    const glm::vec2 t = b.x * uv[0] + b.y * uv[1] + b.z * uv[2];
    tcoords->SetTypedComponent(i, 0, t.x - std::floor(t.x));
    tcoords->SetTypedComponent(i, 1, t.y);
  }
  output->GetPointData()->AddArray(ids);
  output->GetPointData()->AddArray(weights);
  output->GetPointData()->SetTCoords(tcoords);
  for (int a = 0; a < inputFields->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* array = inputFields->GetAbstractArray(a);
    const std::string name = array && array->GetName() ? array->GetName() : "";
    if (name.rfind("Bone", 0) == 0 && name != treeremodel::arrays::BonePose)
    {
      output->GetFieldData()->AddArray(array);
    }
  }
}

void vtkTreeRefinement::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "CameraPosition: " << this->CameraPosition[0] << " " << this->CameraPosition[1]
     << " " << this->CameraPosition[2] << "\n";
  treeremodel::PrintRefinementParameters(os, indent, this->Parameters);
  os << indent << "DisplacementMap: " << static_cast<void*>(this->DisplacementMap) << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "SkinnedOutput: " << this->SkinnedOutput << "\n";
  os << indent << "NumberOfGeneratedTriangles: " << this->NumberOfGeneratedTriangles << "\n";
}
