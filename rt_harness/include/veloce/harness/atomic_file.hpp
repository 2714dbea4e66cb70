#pragma once
//! An output file written atomically: the data goes to a temporary file beside the final
//! path (created when the object is, so an unwritable place fails before the run), and only
//! commit() fsyncs it and renames it over the final name. A run that fails or is interrupted
//! before commit() leaves no file (the temporary one is removed) and an earlier file untouched;
//! a full disk fails commit() with the file unchanged.

#include <fstream>
#include <string>

namespace veloce::harness {

class AtomicFile {
 public:
  //! Creates the temporary file; throws HarnessError(kRuntimeError) naming `option` and path
  //! when it cannot (no such directory, read-only, permission).
  AtomicFile(const std::string& path, const std::string& option, std::ios::openmode mode = std::ios::out);
  //! Removes the temporary file unless committed.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  //! The stream to write to (the temporary file).
  std::ofstream& stream() noexcept { return stream_; }
  //! Flushes, fsyncs and renames to the final path; throws HarnessError(kRuntimeError) when a
  //! write, the flush or the rename failed (the final path is then untouched).
  void commit();
  //! The path the temporary file gets renamed to.
  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  std::string option_;
  std::string temporary_;
  std::ofstream stream_;
  bool committed_ = false;
};

}  // namespace veloce::harness
