#include <veloce/harness/atomic_file.hpp>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <veloce/harness/errors.hpp>

namespace veloce::harness {

namespace {

std::string directory_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const std::size_t slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// The kernel's own limit on links followed in one lookup (Linux: 40).
constexpr int kMaxSymlinks = 40;

// `path` with its directory made absolute and free of links (realpath), so that two names of
// one new file compare equal; unchanged when the directory does not exist.
std::string canonical_directory(const std::string& path) {
  char buffer[PATH_MAX];
  if (::realpath(directory_of(path).c_str(), buffer) == nullptr) return path;
  const std::string dir = buffer;
  return (dir == "/" ? "" : dir) + "/" + base_of(path);
}

}  // namespace

std::string follow_symlinks(const std::string& path, const std::string& option) {
  std::string current = path;
  for (int hops = 0; hops <= kMaxSymlinks; ++hops) {
    struct stat st {};
    if (::lstat(current.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return current;
    std::vector<char> target(static_cast<std::size_t>(st.st_size > 0 ? st.st_size : PATH_MAX) + 1);
    const ssize_t n = ::readlink(current.c_str(), target.data(), target.size() - 1);
    if (n < 0) return current;  // vanished meanwhile: write the name itself
    const std::string link(target.data(), static_cast<std::size_t>(n));
    // A relative target is relative to the link's own directory, not to the working one.
    current = (!link.empty() && link[0] == '/') ? link : directory_of(current) + "/" + link;
  }
  throw HarnessError(ExitCode::kRuntimeError, option + " " + path + ": too many levels of symbolic links");
}

bool same_output_file(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty()) return false;
  std::string ra, rb;
  try {
    ra = follow_symlinks(a, "");
    rb = follow_symlinks(b, "");
  } catch (const HarnessError&) {
    return a == b;  // a symlink loop: opening it reports that
  }
  if (ra == rb || canonical_directory(ra) == canonical_directory(rb)) return true;
  struct stat sa {}, sb {};
  return ::stat(ra.c_str(), &sa) == 0 && ::stat(rb.c_str(), &sb) == 0 && sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

AtomicFile::AtomicFile(const std::string& path, const std::string& option, std::ios::openmode mode)
    : given_(path), option_(option) {
  if (path.empty() || base_of(path).empty()) {
    throw HarnessError(ExitCode::kRuntimeError, option + " '" + path + "': not a file name");
  }
  path_ = follow_symlinks(path, option);
  struct stat st {};
  if (::stat(path_.c_str(), &st) != 0 || S_ISREG(st.st_mode)) {
    open_temporary(mode);
  } else if (S_ISDIR(st.st_mode)) {
    throw HarnessError(ExitCode::kRuntimeError, option + " " + path + ": is a directory; give a file name");
  } else if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
    open_direct(mode);
  } else {
    // A block device or a socket: neither replaced (that destroys it) nor written into.
    throw HarnessError(ExitCode::kRuntimeError,
                       option + " " + path + ": not a regular file, a character device or a FIFO; give a file name");
  }
}

void AtomicFile::open_temporary(std::ios::openmode mode) {
  std::string pattern = directory_of(path_) + "/." + base_of(path_) + ".XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    throw HarnessError(ExitCode::kRuntimeError,
                       option_ + " " + given_ + ": cannot write there: " + std::strerror(errno));
  }
  // mkstemp creates 0600; give the file the mode a plain open would (0666 & ~umask).
  const mode_t mask = ::umask(0);
  ::umask(mask);
  ::fchmod(fd, 0666 & ~mask);
  ::close(fd);
  temporary_ = name.data();
  stream_.open(temporary_, mode | std::ios::out | std::ios::trunc);
  if (!stream_) {
    std::remove(temporary_.c_str());
    throw HarnessError(ExitCode::kRuntimeError, option_ + " " + given_ + ": cannot write there");
  }
}

void AtomicFile::open_direct(std::ios::openmode mode) {
  // Opened now, as a shell redirection would (a FIFO waits here for its reader), so that a
  // device that cannot be opened fails before the run.
  direct_ = true;
  errno = 0;
  stream_.open(path_, mode | std::ios::out);
  if (!stream_) {
    const std::string why = errno != 0 ? std::strerror(errno) : "cannot open it";
    throw HarnessError(ExitCode::kRuntimeError, option_ + " " + given_ + ": cannot write there: " + why);
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    stream_.close();
    if (!direct_) std::remove(temporary_.c_str());
  }
}

void AtomicFile::commit() {
  errno = 0;
  stream_.flush();
  bool ok = static_cast<bool>(stream_);
  int error = errno;
  stream_.close();
  ok = ok && !stream_.fail();
  if (error == 0) error = errno;
  if (ok && !direct_) {
    const int fd = ::open(temporary_.c_str(), O_RDONLY);
    ok = fd >= 0 && ::fsync(fd) == 0;
    error = errno;
    if (fd >= 0) ::close(fd);
  }
  if (!ok) {
    const std::string why = error != 0 ? std::strerror(error) : "write failed";
    throw HarnessError(ExitCode::kRuntimeError, option_ + " " + given_ + ": write failed (" + why + ")" +
                                                    (direct_ ? "" : "; no file written"));
  }
  committed_ = direct_;
  if (direct_) return;
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    throw HarnessError(ExitCode::kRuntimeError,
                       option_ + " " + given_ + ": cannot rename into place: " + std::strerror(errno));
  }
  committed_ = true;
}

}  // namespace veloce::harness
