// SPDX-License-Identifier: BSD-3-Clause
// treeremodel-gltf-bench MESH.vtp OUTDIR [MAX_JOINTS [SECONDS [LEAVES.vtp]]]: the glTF export
// of a remodelled tree (vtkTreeGLTFWriter, skinned, optionally with a wind clip, and with
// LEAVES.vtp from `remodel --leaves` also with and without its leaves) beside VTK's own
// vtkGLTFExporter on the same mesh (no skin, no animation): seconds, bytes, bytes per triangle.
#include "vtkActor.h"
#include "vtkGLTFExporter.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkTreeGLTFWriter.h"
#include "vtkXMLPolyDataReader.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

namespace
{
double Since(std::chrono::steady_clock::time_point start)
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

std::uintmax_t Size(const std::string& path)
{
  std::error_code ec;
  const std::uintmax_t n = std::filesystem::file_size(path, ec);
  return ec ? 0 : n;
}
} // namespace

int main(int argc, char* argv[])
{
  if (argc < 3)
  {
    std::cerr
      << "usage: treeremodel-gltf-bench MESH.vtp OUTDIR [MAX_JOINTS [SECONDS [LEAVES.vtp]]]\n";
    return 2;
  }
  const std::string out = argv[2];
  const int maxJoints = argc > 3 ? std::atoi(argv[3]) : 0;
  const double seconds = argc > 4 ? std::atof(argv[4]) : 0.0;
  auto start = std::chrono::steady_clock::now();
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName(argv[1]);
  reader->Update();
  vtkPolyData* mesh = reader->GetOutput();
  const vtkIdType triangles = mesh->GetNumberOfPolys();
  std::cout << "read .vtp:        " << Since(start) << " s, " << triangles << " triangles\n";

  start = std::chrono::steady_clock::now();
  vtkNew<vtkTreeGLTFWriter> writer;
  writer->SetInputData(mesh);
  const std::string glb = out + "/tree.glb";
  writer->SetFileName(glb.c_str());
  writer->SetMaxJoints(maxJoints);
  writer->SetAnimationDuration(seconds);
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
  {
    return 1;
  }
  const double ours = Since(start);
  std::cout << "vtkTreeGLTFWriter: " << ours << " s, " << Size(glb) << " bytes, "
            << static_cast<double>(Size(glb)) / triangles << " bytes/triangle, "
            << writer->GetNumberOfJoints() << " joints, " << writer->GetNumberOfKeyframes()
            << " keyframes, merge displacement over the clip "
            << writer->GetMergeDisplacementClip() / mesh->GetLength() << " of the tree size\n";

  if (argc > 5)
  {
    // The same write with the leaves as a second primitive.
    vtkNew<vtkXMLPolyDataReader> leafReader;
    leafReader->SetFileName(argv[5]);
    leafReader->Update();
    start = std::chrono::steady_clock::now();
    const std::string leafy = out + "/tree-leaves.glb";
    writer->SetFileName(leafy.c_str());
    writer->SetLeavesData(leafReader->GetOutput());
    if (writer->Write() != 1 || writer->GetErrorCode() != 0)
    {
      return 1;
    }
    std::cout << "with leaves:       " << Since(start) << " s, " << Size(leafy) << " bytes, "
              << writer->GetNumberOfLeafTriangles() << " leaf triangles, "
              << writer->GetNumberOfLeafVertices() << " leaf vertices, "
              << static_cast<double>(Size(leafy) - Size(glb)) /
        std::max<vtkIdType>(1, writer->GetNumberOfLeafTriangles())
              << " bytes/leaf triangle\n";
  }

  start = std::chrono::steady_clock::now();
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(mesh);
  vtkNew<vtkActor> actor;
  actor->SetMapper(mapper);
  vtkNew<vtkRenderer> renderer;
  renderer->AddActor(actor);
  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->AddRenderer(renderer);
  vtkNew<vtkGLTFExporter> exporter;
  exporter->SetRenderWindow(window);
  exporter->SaveNormalOn();
  const std::string gltf = out + "/vtk.gltf";
  exporter->SetFileName(gltf.c_str());
  exporter->Write();
  const double theirs = Since(start);
  std::uintmax_t bytes = Size(gltf);
  for (const auto& entry : std::filesystem::directory_iterator(out))
  {
    if (entry.path().extension() == ".bin")
    {
      bytes += entry.file_size();
    }
  }
  std::cout << "vtkGLTFExporter:   " << theirs << " s, " << bytes << " bytes (.gltf + .bin), "
            << static_cast<double>(bytes) / triangles << " bytes/triangle\n";
  return 0;
}
