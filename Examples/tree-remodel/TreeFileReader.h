// SPDX-License-Identifier: BSD-3-Clause
// The reader for a tree file, shared by tree-remodel and tree-viewer: a QSM cylinder table
// (.csv, .txt) goes to vtkQSMReader, anything else to vtkXfrogReader. Port 0 of either feeds
// vtkTreeRemodeler (a QSM's skeleton skips its skeleton stage).
#ifndef TreeFileReader_h
#define TreeFileReader_h

#include "TreeDataValidation.h" // for CheckVtpStructure
#include "vtkAlgorithm.h"
#include "vtkCommand.h"
#include "vtkNew.h"
#include "vtkQSMReader.h"
#include "vtkSmartPointer.h"
#include "vtkXfrogReader.h"

#include <algorithm>
#include <cctype>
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

/// QSM tables: SimpleForest/rTwig/aRchi CSV, TreeQSM text and TreeQSM's .mat.
inline bool IsQSMFile(const std::string& file)
{
  return EndsWithNoCase(file, ".csv") || EndsWithNoCase(file, ".txt") ||
    EndsWithNoCase(file, ".mat");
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

/// The .vtp structure check before vtkXMLPolyDataReader: treeremodel::CheckVtpStructure
/// (Filters/TreeDataValidation.h), which the forest reader runs too.
inline bool CheckVtpStructure(const std::string& file, std::string& error)
{
  return treeremodel::CheckVtpStructure(file, error);
}

#endif
