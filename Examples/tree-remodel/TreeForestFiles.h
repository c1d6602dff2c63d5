// SPDX-License-Identifier: BSD-3-Clause
// A forest written by tree-remodel: OUT.vtpc (vtkXMLPartitionedDataSetCollectionWriter), the
// index, beside its data folder OUT/ of one .vtp per tree, which VTK names after the index;
// or OUT.vtm, the same blocks as a multiblock (vtkXMLMultiBlockDataWriter) for the readers
// that predate .vtpc (the collection's field data, FailedTrees among it, kept as well).
// All of a run's forests are written into one temporary folder (`.tree-remodel-XXXXXX`
// beside the first) and moved into place only when every one is written: all or nothing,
// as treefiles::OutputSet does for single files. A data folder that exists already is
// replaced only when it holds nothing but an earlier forest's own files (OUT_*.vtp).
#ifndef TreeForestFiles_h
#define TreeForestFiles_h

#include "TreeOutputFiles.h"

#include "vtkConvertToMultiBlockDataSet.h"
#include "vtkMultiBlockDataSet.h"
#include "vtkMultiPieceDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkXMLMultiBlockDataWriter.h"
#include "vtkXMLPartitionedDataSetCollectionWriter.h"

#include <filesystem>
#include <string>
#include <vector>

namespace treefiles
{
class ForestOutputSet
{
public:
  ForestOutputSet() = default;
  ForestOutputSet(const ForestOutputSet&) = delete;
  ForestOutputSet& operator=(const ForestOutputSet&) = delete;
  ~ForestOutputSet() { this->Abandon(); }

  /// Checks `path` (OUT.vtpc or OUT.vtm) and its data folder OUT/ as an output; false with a
  /// message.
  bool Add(const std::string& path, const std::vector<std::string>& inputs, std::string& error)
  {
    namespace fs = std::filesystem;
    const fs::path index(path);
    if (index.extension() != ".vtpc" && index.extension() != ".vtm")
    {
      error = path + ": a forest is written as .vtpc (or .vtm)";
      return false;
    }
    if (!this->Checks.Add(path, inputs, error))
    {
      return false;
    }
    const fs::path data = index.parent_path() / index.stem();
    std::error_code ec;
    const auto status = fs::symlink_status(data, ec);
    if (fs::exists(status))
    {
      if (!fs::is_directory(status))
      {
        error = path + ": its data folder " + data.string() + " is in the way (not a folder)";
        return false;
      }
      const std::string prefix = index.stem().string() + "_";
      for (const auto& item : fs::directory_iterator(data, ec))
      {
        const std::string name = item.path().filename().string();
        if (!item.is_regular_file(ec) || name.rfind(prefix, 0) != 0 ||
          item.path().extension() != ".vtp")
        {
          error = path + ": its data folder " + data.string() + " holds " + name +
            ", not only an earlier forest's files: not replaced";
          return false;
        }
      }
      for (const std::string& input : inputs)
      {
        if (fs::equivalent(data, input, ec))
        {
          error = path + ": its data folder " + data.string() + " is the input";
          return false;
        }
      }
    }
    this->Paths.push_back(path);
    return true;
  }

  /// Writes `forest` for output `path` (added before) into the temporary folder.
  bool Write(const std::string& path,
    vtkPartitionedDataSetCollection* forest,
    int compressor,
    std::string& error)
  {
    namespace fs = std::filesystem;
    if (this->Folder.empty())
    {
      std::string name = FolderOf(path) + "/.tree-remodel-XXXXXX";
      if (!::mkdtemp(&name[0]))
      {
        error = path + ": cannot make a temporary folder beside it";
        return false;
      }
      this->Folder = name;
    }
    // One subfolder per output, so that two outputs with one stem cannot collide.
    const fs::path place =
      fs::path(this->Folder) / std::to_string(this->Written.size()) / fs::path(path).filename();
    std::error_code ec;
    fs::create_directories(place.parent_path(), ec);
    bool written = false;
    if (place.extension() == ".vtm")
    {
      vtkNew<vtkConvertToMultiBlockDataSet> convert;
      convert->SetInputData(forest);
      convert->Update();
      vtkMultiBlockDataSet* blocks = convert->GetOutput();
      for (unsigned int b = 0; b < blocks->GetNumberOfBlocks(); ++b)
      {
        // A failed tree's block has no piece, which VTK 9.1's writer takes for a failure;
        // an empty block (its name kept) writes as an entry without a file.
        auto* pieces = vtkMultiPieceDataSet::SafeDownCast(blocks->GetBlock(b));
        if (pieces && pieces->GetNumberOfPieces() == 0)
        {
          blocks->SetBlock(b, nullptr);
        }
      }
      vtkNew<vtkXMLMultiBlockDataWriter> writer;
      writer->SetInputData(blocks);
      written = !ec && WriteWith(writer.Get(), place, compressor);
    }
    else
    {
      vtkNew<vtkXMLPartitionedDataSetCollectionWriter> writer;
      writer->SetInputData(forest);
      written = !ec && WriteWith(writer.Get(), place, compressor);
    }
    if (!written)
    {
      error = "cannot write " + path;
      return false;
    }
    this->Written.push_back({ path, place.string() });
    return true;
  }

  /// Moves every written forest into place; false (and the temporaries removed) on failure.
  bool Commit(std::string& error)
  {
    namespace fs = std::filesystem;
    if (this->Written.size() != this->Paths.size())
    {
      error = "a forest output was not written";
      this->Abandon();
      return false;
    }
    std::error_code ec;
    for (const auto& [path, place] : this->Written)
    {
      const fs::path index(path);
      const fs::path data = index.parent_path() / index.stem();
      const fs::path newData = fs::path(place).parent_path() / index.stem();
      const fs::path old = fs::path(place).parent_path() / ".old";
      if (fs::exists(data, ec))
      {
        fs::rename(data, old, ec); // an earlier forest's files (checked in Add)
      }
      if (!ec && fs::exists(newData))
      {
        fs::rename(newData, data, ec);
      }
      if (!ec)
      {
        fs::rename(place, index, ec);
      }
      if (ec)
      {
        error = path + ": cannot move the forest into place: " + ec.message();
        this->Abandon();
        return false;
      }
    }
    this->Written.clear();
    this->Paths.clear();
    this->Abandon();
    return true;
  }

  void Abandon()
  {
    if (!this->Folder.empty())
    {
      std::error_code ec;
      std::filesystem::remove_all(this->Folder, ec);
      this->Folder.clear();
    }
    this->Written.clear();
  }

private:
  template<typename Writer>
  static bool WriteWith(Writer* writer, const std::filesystem::path& place, int compressor)
  {
    writer->SetFileName(place.string().c_str());
    writer->SetCompressorType(compressor);
    return writer->Write() && writer->GetErrorCode() == 0;
  }

  OutputSet Checks; // the index file's checks; never written through
  std::vector<std::string> Paths;
  std::vector<std::pair<std::string, std::string>> Written;
  std::string Folder;
};
} // namespace treefiles
#endif
