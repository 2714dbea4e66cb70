// Reliability of the harness's command line and outputs (issue 12): the true cycle count in
// the too-long message, negative joints and CPUs refused, and report files written atomically
// so that a failed run leaves no file (or the earlier one untouched); only a regular file is
// replaced (reliability, round two): a symlink's target is written, a device or FIFO straight
// through.

#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/harness/atomic_file.hpp>
#include <veloce/harness/errors.hpp>
#include <veloce/harness/harness.hpp>
#include <veloce/harness/options.hpp>

namespace vh = veloce::harness;

namespace {

vh::ParseResult parse(std::vector<std::string> args) {
  args.insert(args.begin(), "veloce-rt-harness");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  return vh::parse_options(static_cast<int>(argv.size()), argv.data());
}

int run_main(std::vector<std::string> args, std::string* err_text = nullptr) {
  args.insert(args.begin(), "veloce-rt-harness");
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  std::ostringstream out, err;
  const int code = vh::harness_main(static_cast<int>(argv.size()), argv.data(), out, err);
  if (err_text != nullptr) *err_text = err.str();
  return code;
}

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::string read(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

// Temporary files left in dir for the final name `name` (they are ".<name>.XXXXXX").
int leftovers(const std::string& dir, const std::string& name) {
  DIR* d = ::opendir(dir.c_str());
  if (d == nullptr) return -1;
  int n = 0;
  const std::string prefix = "." + name + ".";
  while (const dirent* e = ::readdir(d)) {
    if (std::string(e->d_name).rfind(prefix, 0) == 0) ++n;
  }
  ::closedir(d);
  return n;
}

std::string temp_dir() {
  std::string dir = ::testing::TempDir() + "veloce_output_test_XXXXXX";
  std::vector<char> name(dir.begin(), dir.end());
  name.push_back('\0');
  if (::mkdtemp(name.data()) == nullptr) return ::testing::TempDir();
  return std::string(name.data());
}

}  // namespace

TEST(OptionsReliability, TheTooLongMessageGivesTheTrueCycleCount) {
  const vh::ParseResult r = parse({"--duration-s", "4000"});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error.find("the run would take 40000000 cycles; at most 36000000"), std::string::npos) << r.error;
  const vh::ParseResult c = parse({"--cycles", "50000000"});
  ASSERT_FALSE(c.ok());
  EXPECT_NE(c.error.find("50000000 cycles"), std::string::npos) << c.error;
}

TEST(OptionsReliability, NegativeJointsAndCpusAreRefused) {
  for (const std::string option : {"--inject-joint", "--cpu"}) {
    for (const std::string value : {"-1", "-2"}) {
      std::vector<std::string> args = {option, value};
      if (option == "--inject-joint") args = {"--inject-nan-at-s", "0.5", option, value};
      const vh::ParseResult r = parse(args);
      EXPECT_FALSE(r.ok()) << option << " " << value;
      EXPECT_NE(r.error.find(option), std::string::npos) << r.error;
    }
  }
  EXPECT_TRUE(parse({"--cpu", "0"}).ok());
  EXPECT_TRUE(parse({"--inject-nan-at-s", "0.5", "--inject-joint", "0"}).ok());
}

TEST(AtomicFile, NothingAppearsUntilCommitAndAnUncommittedFileVanishes) {
  const std::string dir = temp_dir();
  const std::string path = dir + "/report.json";
  {
    vh::AtomicFile f(path, "--json");
    f.stream() << "{\"half\": ";
    EXPECT_FALSE(exists(path));
  }  // destroyed without commit: a failed run
  EXPECT_FALSE(exists(path));
  EXPECT_EQ(leftovers(dir, "report.json"), 0);
  {
    vh::AtomicFile f(path, "--json");
    f.stream() << "{}\n";
    f.commit();
  }
  EXPECT_EQ(read(path), "{}\n");
  EXPECT_EQ(leftovers(dir, "report.json"), 0);
  std::remove(path.c_str());
}

TEST(AtomicFile, AnUnwritablePlaceFailsAtOnceNamingTheOption) {
  try {
    vh::AtomicFile f("/nonexistent-dir/r.json", "--json");
    FAIL() << "no exception";
  } catch (const vh::HarnessError& e) {
    EXPECT_EQ(e.code(), vh::ExitCode::kRuntimeError);
    EXPECT_NE(std::string(e.what()).find("--json /nonexistent-dir/r.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(vh::AtomicFile(::testing::TempDir(), "--json"), vh::HarnessError);  // a directory
}

TEST(AtomicFile, AFullDiskFailsCommitAndKeepsTheEarlierFile) {
  // A write that fails (ENOSPC) sets the stream's badbit; force that state, as a full disk would.
  const std::string dir = temp_dir();
  const std::string path = dir + "/r.json";
  { std::ofstream(path) << "earlier\n"; }
  {
    vh::AtomicFile f(path, "--json");
    f.stream() << "new";
    f.stream().setstate(std::ios::badbit);  // what a failed write (ENOSPC) does to the stream
    EXPECT_THROW(f.commit(), vh::HarnessError);
  }
  EXPECT_EQ(read(path), "earlier\n");
  EXPECT_EQ(leftovers(dir, "r.json"), 0);
  std::remove(path.c_str());
}

TEST(HarnessMainReliability, AFailedRunLeavesNoReportAndKeepsAnEarlierOne) {
  const std::string dir = temp_dir();
  const std::string json = dir + "/r.json", dump = dir + "/r.csv";
  std::string err;
  // A CPU that does not exist: the run fails after the outputs were opened.
  const int code = run_main({"--controller", "pd", "--cycles", "100", "--priority", "0", "--cpu-dma-latency", "-1",
                             "--cpu", "1023", "--json", json, "--dump", dump}, &err);
  EXPECT_NE(code, 0) << err;
  EXPECT_NE(err.find("--cpu 1023"), std::string::npos) << err;
  EXPECT_FALSE(exists(json)) << "a failed run must leave no (0-byte) report";
  EXPECT_FALSE(exists(dump));
  EXPECT_EQ(leftovers(dir, "r.json"), 0);
  { std::ofstream(json) << "earlier\n"; }
  EXPECT_NE(run_main({"--controller", "pd", "--cycles", "100", "--priority", "0", "--cpu-dma-latency", "-1", "--cpu",
                      "1023", "--json", json}),
            0);
  EXPECT_EQ(read(json), "earlier\n");
  // A good run replaces it with the complete report.
  EXPECT_EQ(run_main({"--controller", "pd", "--cycles", "100", "--priority", "0", "--cpu-dma-latency", "-1", "--quiet",
                      "--json", json}),
            0);
  const std::string report = read(json);
  EXPECT_NE(report.find("\"executed\": 100"), std::string::npos);
  EXPECT_EQ(report.back(), '\n');
  std::remove(json.c_str());
}

namespace {

bool is_symlink(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode);
}

bool is_char_device(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISCHR(st.st_mode);
}

}  // namespace

TEST(AtomicFile, ASymlinkSurvivesAndItsTargetIsWritten) {
  const std::string dir = temp_dir();
  const std::string target = dir + "/target.json", link = dir + "/link.json";
  { std::ofstream(target) << "earlier\n"; }
  ASSERT_EQ(::symlink("target.json", link.c_str()), 0);  // relative: resolved from the link's directory
  {
    vh::AtomicFile f(link, "--json");
    EXPECT_EQ(f.path(), dir + "/target.json");
    f.stream() << "{}\n";
    f.commit();
  }
  EXPECT_TRUE(is_symlink(link)) << "the link was replaced by a regular file";
  EXPECT_EQ(read(target), "{}\n");
  EXPECT_EQ(leftovers(dir, "target.json"), 0);
  // A dangling link: its target is created, the link kept.
  const std::string dangling = dir + "/dangling.json";
  ASSERT_EQ(::symlink((dir + "/new.json").c_str(), dangling.c_str()), 0);
  {
    vh::AtomicFile f(dangling, "--json");
    f.stream() << "new\n";
    f.commit();
  }
  EXPECT_TRUE(is_symlink(dangling));
  EXPECT_EQ(read(dir + "/new.json"), "new\n");
  // A loop is an error naming the option, not a hang.
  const std::string loop = dir + "/loop.json";
  ASSERT_EQ(::symlink("loop.json", loop.c_str()), 0);
  EXPECT_THROW(vh::AtomicFile(loop, "--json"), vh::HarnessError);
  for (const std::string& p : {target, link, dangling, dir + "/new.json", loop}) std::remove(p.c_str());
}

TEST(AtomicFile, AFifoIsWrittenStraightThroughToItsReader) {
  const std::string dir = temp_dir();
  const std::string fifo = dir + "/report.fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] { received = read(fifo); });
  {
    vh::AtomicFile f(fifo, "--json");
    EXPECT_TRUE(f.direct());
    f.stream() << "{\"fifo\": true}\n";
    f.commit();
  }
  reader.join();
  EXPECT_EQ(received, "{\"fifo\": true}\n");
  struct stat st {};
  ASSERT_EQ(::lstat(fifo.c_str(), &st), 0);
  EXPECT_TRUE(S_ISFIFO(st.st_mode)) << "the FIFO was replaced by a regular file";
  EXPECT_EQ(leftovers(dir, "report.fifo"), 0);
  std::remove(fifo.c_str());
}

TEST(AtomicFile, DevNullStaysACharacterDeviceAndDevFullIsAWriteError) {
  ASSERT_TRUE(is_char_device("/dev/null"));
  {
    vh::AtomicFile f("/dev/null", "--json");
    EXPECT_TRUE(f.direct());
    f.stream() << "{}\n";
    f.commit();
  }
  EXPECT_TRUE(is_char_device("/dev/null"));
  if (!is_char_device("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  try {
    vh::AtomicFile f("/dev/full", "--json");
    f.stream() << "{}\n";
    f.commit();
    FAIL() << "a write to /dev/full succeeded";
  } catch (const vh::HarnessError& e) {
    EXPECT_EQ(e.code(), vh::ExitCode::kRuntimeError);
    EXPECT_NE(std::string(e.what()).find("--json /dev/full: write failed"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(is_char_device("/dev/full"));
}

TEST(HarnessMainReliability, ARunIntoDevFullFailsAndDevNullIsKept) {
  if (!is_char_device("/dev/full")) GTEST_SKIP() << "no /dev/full here";
  std::string err;
  EXPECT_EQ(run_main({"--controller", "pd", "--cycles", "100", "--priority", "0", "--cpu-dma-latency", "-1", "--quiet",
                      "--json", "/dev/full"},
                     &err),
            static_cast<int>(vh::ExitCode::kRuntimeError));
  EXPECT_NE(err.find("--json /dev/full: write failed"), std::string::npos) << err;
  EXPECT_TRUE(is_char_device("/dev/full"));
  EXPECT_EQ(run_main({"--controller", "pd", "--cycles", "100", "--priority", "0", "--cpu-dma-latency", "-1", "--quiet",
                      "--json", "/dev/null", "--dump", "/dev/null"}),
            static_cast<int>(vh::ExitCode::kBadArguments));  // one device for two outputs: refused
  EXPECT_EQ(run_main({"--controller", "pd", "--cycles", "100", "--priority", "0", "--cpu-dma-latency", "-1", "--quiet",
                      "--json", "/dev/null"}),
            static_cast<int>(vh::ExitCode::kOk));
  EXPECT_TRUE(is_char_device("/dev/null"));
}

TEST(OptionsReliability, TheReportAndTheDumpMustBeTwoFiles) {
  const std::string dir = temp_dir();
  const vh::ParseResult same = parse({"--json", dir + "/x.csv", "--dump", dir + "/x.csv"});
  ASSERT_FALSE(same.ok());
  EXPECT_NE(same.error.find("--json and --dump name the same file"), std::string::npos) << same.error;
  // The same file under two names: through a symlink, or with ./ in the path.
  ASSERT_EQ(::symlink((dir + "/x.csv").c_str(), (dir + "/alias.csv").c_str()), 0);
  EXPECT_FALSE(parse({"--json", dir + "/alias.csv", "--dump", dir + "/x.csv"}).ok());
  EXPECT_FALSE(parse({"--json", dir + "/./x.csv", "--dump", dir + "/x.csv"}).ok());
  EXPECT_TRUE(parse({"--json", dir + "/x.json", "--dump", dir + "/x.csv"}).ok());
  std::remove((dir + "/alias.csv").c_str());
}
