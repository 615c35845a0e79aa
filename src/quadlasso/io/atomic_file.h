#pragma once
//! \file atomic_file.h
//! Outputs are written to a temporary file in the destination's folder and renamed into place
//! only when complete, so a failed or killed run leaves either no file or the previous one.
//! Open temporaries are registered so that a signal handler can remove them.

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace quadlasso {

class AtomicFile {
 public:
  //! Creates the temporary file next to `path`. Throws OutputError when the folder does not
  //! exist or is not writable.
  explicit AtomicFile(std::string path);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  //! Removes the temporary file unless commit() succeeded.
  ~AtomicFile();

  //! Appends bytes; throws OutputError on a write error (disk full, I/O error).
  void write(std::string_view bytes);
  //! Flushes and syncs the written bytes (throws OutputError on a write error). A command with
  //! several outputs syncs them all before it commits any, so that a full disk leaves none.
  void sync();
  //! Flushes, syncs and renames the temporary file onto the destination.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return temp_; }

 private:
  std::string path_;
  std::string temp_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
  int slot_ = -1;
};

//! Writes a whole file atomically.
void write_file_atomically(const std::string& path, std::string_view bytes);

//! A private folder under the system's temporary folder, removed with its files on destruction
//! (and by remove_all_temporaries on a signal).
class TemporaryFolder {
 public:
  TemporaryFolder();
  TemporaryFolder(const TemporaryFolder&) = delete;
  TemporaryFolder& operator=(const TemporaryFolder&) = delete;
  ~TemporaryFolder();
  //! A path inside the folder; the file is registered for removal.
  std::string file(const std::string& name);
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int slot_ = -1;
  std::vector<int> file_slots_;
};

//! Removes every registered temporary (async-signal-safe: for signal handlers).
void remove_all_temporaries() noexcept;

//! Whether this process has begun renaming an output into place (async-signal-safe). From then
//! on a command only finishes putting its outputs in place; a signal handler that stopped it
//! there would leave one output without the others (a mesh without its log) while saying that
//! nothing was written.
bool outputs_committing() noexcept;

}  // namespace quadlasso
