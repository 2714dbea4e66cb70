#include <veloce/harness/atomic_file.hpp>

#include <cerrno>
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

}  // namespace

AtomicFile::AtomicFile(const std::string& path, const std::string& option, std::ios::openmode mode)
    : path_(path), option_(option) {
  if (path.empty() || base_of(path).empty()) {
    throw HarnessError(ExitCode::kRuntimeError, option + " '" + path + "': not a file name");
  }
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) {
    throw HarnessError(ExitCode::kRuntimeError, option + " " + path + ": is a directory; give a file name");
  }
  std::string pattern = directory_of(path) + "/." + base_of(path) + ".XXXXXX";
  std::vector<char> name(pattern.begin(), pattern.end());
  name.push_back('\0');
  const int fd = ::mkstemp(name.data());
  if (fd < 0) {
    throw HarnessError(ExitCode::kRuntimeError,
                       option + " " + path + ": cannot write there: " + std::strerror(errno));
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
    throw HarnessError(ExitCode::kRuntimeError, option + " " + path + ": cannot write there");
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    stream_.close();
    std::remove(temporary_.c_str());
  }
}

void AtomicFile::commit() {
  stream_.flush();
  bool ok = static_cast<bool>(stream_);
  stream_.close();
  ok = ok && !stream_.fail();
  if (ok) {
    const int fd = ::open(temporary_.c_str(), O_RDONLY);
    ok = fd >= 0 && ::fsync(fd) == 0;
    if (fd >= 0) ::close(fd);
  }
  if (!ok) {
    const std::string why = errno != 0 ? std::strerror(errno) : "write failed";
    throw HarnessError(ExitCode::kRuntimeError, option_ + " " + path_ + ": write failed (" + why + "); no file written");
  }
  if (std::rename(temporary_.c_str(), path_.c_str()) != 0) {
    throw HarnessError(ExitCode::kRuntimeError,
                       option_ + " " + path_ + ": cannot rename into place: " + std::strerror(errno));
  }
  committed_ = true;
}

}  // namespace veloce::harness
