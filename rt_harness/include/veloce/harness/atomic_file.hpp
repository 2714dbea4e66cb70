#pragma once
//! An output file written atomically: the data goes to a temporary file beside the final
//! path (created when the object is, so an unwritable place fails before the run), and only
//! commit() fsyncs it and renames it over the final name. A run that fails or is interrupted
//! before commit() leaves no file (the temporary one is removed) and an earlier file untouched;
//! a full disk fails commit() with the file unchanged.
//!
//! Only a regular file (or a new name) is replaced that way. A symlink is followed and its
//! target written atomically (the temporary file beside the target, so the link survives, as
//! editors do). A character device or a FIFO (/dev/null, /dev/stdout, a pipe) is written
//! straight through: renaming over it would put a regular file in place of the device. Its
//! write errors (ENOSPC from /dev/full, EPIPE) fail commit() like a full disk's.

#include <fstream>
#include <string>

namespace veloce::harness {

//! `path` with every symlink of its last component followed (a dangling link gives the path it
//! points to, which the write then creates); any other path unchanged. Throws
//! HarnessError(kRuntimeError) naming `option` on a symlink loop.
std::string follow_symlinks(const std::string& path, const std::string& option);

//! True when the two output paths would write the same file: equal once their symlinks are
//! followed, or the same existing file (device and inode) under two names.
bool same_output_file(const std::string& a, const std::string& b);

class AtomicFile {
 public:
  //! Creates the temporary file (or opens the device or FIFO); throws
  //! HarnessError(kRuntimeError) naming `option` and path when it cannot (no such directory,
  //! read-only, permission, a directory, a block device or socket).
  AtomicFile(const std::string& path, const std::string& option, std::ios::openmode mode = std::ios::out);
  //! Removes the temporary file unless committed.
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  //! The stream to write to (the temporary file, or the device or FIFO itself).
  std::ofstream& stream() noexcept { return stream_; }
  //! Flushes, fsyncs and renames to the final path (a device or FIFO: flushes and closes it);
  //! throws HarnessError(kRuntimeError) when a write, the flush or the rename failed (the
  //! final path is then untouched).
  void commit();
  //! The path the temporary file gets renamed to (a symlink's target).
  const std::string& path() const noexcept { return path_; }
  //! True when the path is a character device or FIFO, written straight through.
  bool direct() const noexcept { return direct_; }

 private:
  void open_temporary(std::ios::openmode mode);
  void open_direct(std::ios::openmode mode);

  std::string given_;  // the path as given, for messages
  std::string path_;
  std::string option_;
  std::string temporary_;
  std::ofstream stream_;
  bool direct_ = false;
  bool committed_ = false;
};

}  // namespace veloce::harness
