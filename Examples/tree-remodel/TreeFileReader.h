// SPDX-License-Identifier: BSD-3-Clause
// The reader for a tree file, shared by tree-remodel and tree-viewer: a QSM cylinder table
// (.csv, .txt) goes to vtkQSMReader, anything else to vtkXfrogReader. Port 0 of either feeds
// vtkTreeRemodeler (a QSM's skeleton skips its skeleton stage).
#ifndef TreeFileReader_h
#define TreeFileReader_h

#include "vtkAlgorithm.h"
#include "vtkCommand.h"
#include "vtkNew.h"
#include "vtkQSMReader.h"
#include "vtkSmartPointer.h"
#include "vtkXMLDataElement.h"
#include "vtkXMLDataParser.h"
#include "vtkXfrogReader.h"

#include <algorithm>
#include <cctype>
#include <cstring>
#include <string>

/// True when `file` ends with `tail`, ignoring case.
inline bool EndsWithNoCase(const std::string& file, const std::string& tail)
{
  return file.size() >= tail.size() &&
    std::equal(tail.rbegin(),
      tail.rend(),
      file.rbegin(),
      [](char a, char b)
      {
        return std::tolower(static_cast<unsigned char>(a)) ==
          std::tolower(static_cast<unsigned char>(b));
      });
}

/// QSM tables: SimpleForest/rTwig/aRchi CSV, TreeQSM text.
inline bool IsQSMFile(const std::string& file)
{
  return EndsWithNoCase(file, ".csv") || EndsWithNoCase(file, ".txt");
}

/// A reader for `file`, its file name set.
inline vtkSmartPointer<vtkAlgorithm> NewTreeFileReader(const std::string& file,
  bool separateTrees = false)
{
  if (IsQSMFile(file))
  {
    auto reader = vtkSmartPointer<vtkQSMReader>::New();
    reader->SetFileName(file.c_str());
    reader->SetSeparateTrees(separateTrees);
    return reader;
  }
  auto reader = vtkSmartPointer<vtkXfrogReader>::New();
  reader->SetFileName(file.c_str());
  return reader;
}

/// VTK 9.1's vtkXMLPolyDataReader dereferences attributes it never checks: a data array
/// without `type` or `format`, or an `InformationKey` with fewer `Value`s than its `length`,
/// crash it (found by fuzz_vtp_xml; Testing/Fuzz/vtk-xml-reader-crashes). This parses the
/// XML (VTK's own parser, which stops at the appended data) and refuses those forms, naming
/// the file and the element, before the reader sees the file.
inline bool CheckVtpStructure(const std::string& file, std::string& error)
{
  // The parser reports through VTK's error macro: a silent observer keeps it off stderr.
  class Quiet : public vtkCommand
  {
  public:
    static Quiet* New() { return new Quiet; }
    void Execute(vtkObject*, unsigned long, void*) override {}
  };
  vtkNew<Quiet> quiet;
  vtkNew<vtkXMLDataParser> parser;
  parser->AddObserver(vtkCommand::ErrorEvent, quiet);
  parser->AddObserver(vtkCommand::WarningEvent, quiet);
  parser->SetFileName(file.c_str());
  if (!parser->Parse() || !parser->GetRootElement())
  {
    error = file + ": not a VTK XML file (the XML does not parse)";
    return false;
  }
  // Every child of these elements is read as a data array.
  static const char* const arrayParents[] = { "FieldData",
    "PointData",
    "CellData",
    "Points",
    "Verts",
    "Lines",
    "Polys",
    "Strips",
    "Coordinates" };
  auto isArrayParent = [](const char* name)
  {
    return name &&
      std::any_of(std::begin(arrayParents),
        std::end(arrayParents),
        [name](const char* parent) { return std::strcmp(name, parent) == 0; });
  };
  // VTK 9.1's elements keep no line numbers: the element's path names it instead.
  auto step = [](vtkXMLDataElement* e)
  {
    const char* arrayName = e->GetAttribute("Name");
    return std::string("<") + (e->GetName() ? e->GetName() : "?") +
      (arrayName ? std::string(" Name=\"") + arrayName + "\"" : std::string()) + ">";
  };
  bool ok = true;
  auto walk = [&](auto&& self, vtkXMLDataElement* e, bool isArray, std::string path) -> void
  {
    if (!ok)
    {
      return;
    }
    path += step(e);
    auto where = [&file, &path](vtkXMLDataElement*) { return file + ": " + path; };
    const char* name = e->GetName();
    if (isArray && (!e->GetAttribute("type") || !e->GetAttribute("format")))
    {
      error = where(e) + " has no type or format: not a data array VTK can read";
      ok = false;
      return;
    }
    int length = 0;
    if (name && std::strcmp(name, "InformationKey") == 0 && e->GetScalarAttribute("length", length))
    {
      int values = 0;
      for (int c = 0; c < e->GetNumberOfNestedElements(); ++c)
      {
        const char* child = e->GetNestedElement(c)->GetName();
        values += child && std::strcmp(child, "Value") == 0 ? 1 : 0;
      }
      if (values != length)
      {
        error = where(e) + " says length " + std::to_string(length) + " but holds " +
          std::to_string(values) + " values";
        ok = false;
        return;
      }
    }
    const bool childrenAreArrays = isArrayParent(name);
    for (int c = 0; c < e->GetNumberOfNestedElements() && ok; ++c)
    {
      self(self, e->GetNestedElement(c), childrenAreArrays, path);
    }
  };
  walk(walk, parser->GetRootElement(), false, std::string());
  return ok;
}

#endif
