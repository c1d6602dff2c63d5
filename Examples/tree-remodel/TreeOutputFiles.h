// SPDX-License-Identifier: BSD-3-Clause
// Safe input and output paths for tree-remodel, tree-viewer and the benchmarks.
//
// - An input must be a regular file: a FIFO would block the reader forever, a device or a
//   folder never ends or makes no sense. stat() tells without opening it.
// - An output is refused when it is a symbolic link, a device, a FIFO, a socket or a
//   folder (the temporary-and-rename would replace it: `--mesh /dev/null` as root would
//   replace the system's /dev/null), when it is one of the run's inputs, when two outputs
//   of one run are the same file, and when its folder does not exist.
// - Every output of a run is written to a short temporary in its own folder
//   (`.tree-remodel-XXXXXX`, so a 255-byte name still fits), and only when all of them are
//   written are they renamed into place: a run writes all of its outputs or none.
#ifndef TreeOutputFiles_h
#define TreeOutputFiles_h

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace treefiles
{
/// The folder part of `path` ("." for a bare name).
inline std::string FolderOf(const std::string& path)
{
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

/// False with "<path>: ..." unless `path` names an existing regular file.
inline bool CheckInputFile(const std::string& path, std::string& error)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    error = path + ": " + std::strerror(errno);
    return false;
  }
  if (!S_ISREG(st.st_mode))
  {
    error = path + ": not a regular file (" +
      (S_ISDIR(st.st_mode)       ? "a folder"
          : S_ISFIFO(st.st_mode) ? "a FIFO"
                                 : "a device or socket") +
      "); name a tree file";
    return false;
  }
  return true;
}

/// The outputs of one run, written to temporaries and renamed into place together.
class OutputSet
{
public:
  OutputSet() = default;
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;
  ~OutputSet() { this->Abandon(); }

  /// Checks `path` as an output of a run reading `inputs`; false with a message naming it.
  bool Add(const std::string& path, const std::vector<std::string>& inputs, std::string& error)
  {
    if (path.empty())
    {
      error = "an output path is empty";
      return false;
    }
    struct stat folder;
    const std::string dir = FolderOf(path);
    if (::stat(dir.c_str(), &folder) != 0 || !S_ISDIR(folder.st_mode))
    {
      error = path + ": the folder " + dir + " does not exist";
      return false;
    }
    struct stat st;
    if (::lstat(path.c_str(), &st) == 0)
    {
      if (S_ISLNK(st.st_mode) || !S_ISREG(st.st_mode))
      {
        error = path + ": not replaced: it is " +
          (S_ISLNK(st.st_mode)       ? std::string("a symbolic link")
              : S_ISDIR(st.st_mode)  ? std::string("a folder")
              : S_ISFIFO(st.st_mode) ? std::string("a FIFO")
                                     : std::string("a device or socket")) +
          ", not a regular file";
        return false;
      }
      for (const std::string& input : inputs)
      {
        struct stat in;
        if (::stat(input.c_str(), &in) == 0 && in.st_dev == st.st_dev && in.st_ino == st.st_ino)
        {
          error = path + ": is the input " + input + "; write the output elsewhere";
          return false;
        }
      }
      for (const Entry& other : this->Entries)
      {
        struct stat o;
        if (::stat(other.Path.c_str(), &o) == 0 && o.st_dev == st.st_dev && o.st_ino == st.st_ino)
        {
          error = path + ": given for two outputs (also as " + other.Path + ")";
          return false;
        }
      }
    }
    for (const Entry& other : this->Entries)
    {
      if (other.Path == path)
      {
        error = path + ": given for two outputs";
        return false;
      }
    }
    this->Entries.push_back({ path, "" });
    return true;
  }

  /// A new, empty temporary beside output `path` (added before); empty on failure.
  std::string Temporary(const std::string& path)
  {
    for (Entry& e : this->Entries)
    {
      if (e.Path == path)
      {
        std::string name = FolderOf(path) + "/.tree-remodel-XXXXXX";
        const int fd = ::mkstemp(&name[0]);
        if (fd < 0)
        {
          return "";
        }
        ::close(fd);
        if (!e.Temporary.empty())
        {
          std::remove(e.Temporary.c_str());
        }
        e.Temporary = name;
        return name;
      }
    }
    return "";
  }

  /// Renames every written temporary into place. False (and nothing more renamed) when one
  /// fails.
  bool Commit(std::string& error)
  {
    for (Entry& e : this->Entries)
    {
      if (e.Temporary.empty())
      {
        error = e.Path + ": was not written";
        this->Abandon();
        return false;
      }
    }
    for (Entry& e : this->Entries)
    {
      // mkstemp makes 0600 files: give the output the usual permissions.
      const mode_t mask = ::umask(0);
      ::umask(mask);
      ::chmod(e.Temporary.c_str(), 0666 & ~mask);
      if (std::rename(e.Temporary.c_str(), e.Path.c_str()) != 0)
      {
        error = e.Path + ": cannot move the output into place: " + std::strerror(errno);
        this->Abandon();
        return false;
      }
      e.Temporary.clear();
    }
    return true;
  }

  /// Removes the temporaries not renamed yet.
  void Abandon()
  {
    for (Entry& e : this->Entries)
    {
      if (!e.Temporary.empty())
      {
        std::remove(e.Temporary.c_str());
        e.Temporary.clear();
      }
    }
  }

private:
  struct Entry
  {
    std::string Path;
    std::string Temporary;
  };
  std::vector<Entry> Entries;
};
} // namespace treefiles
#endif
