// The per-cycle dump: CSV rows and the NPY layout NumPy expects.

#include <cstring>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <veloce/harness/dump.hpp>

namespace vh = veloce::harness;

namespace {
std::vector<vh::CycleRecord> records(int n) {
  std::vector<vh::CycleRecord> r(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k) {
    r[static_cast<std::size_t>(k)].release_ns = 100'000LL * k;
    r[static_cast<std::size_t>(k)].latency_ns = 1000 + k;
    r[static_cast<std::size_t>(k)].torque[2] = 0.5f * static_cast<float>(k);
    r[static_cast<std::size_t>(k)].flags = vh::kDeadlineMiss;
  }
  return r;
}
}  // namespace

TEST(Dump, FormatFromTheExtension) {
  vh::DumpFormat f;
  ASSERT_TRUE(vh::dump_format_for("run.csv", f));
  EXPECT_EQ(f, vh::DumpFormat::kCsv);
  ASSERT_TRUE(vh::dump_format_for("/tmp/x.npy", f));
  EXPECT_EQ(f, vh::DumpFormat::kNpy);
  EXPECT_FALSE(vh::dump_format_for("run.json", f));
  EXPECT_FALSE(vh::dump_format_for(".npy", f));
}

TEST(Dump, CsvHasAHeaderAndOneLinePerCycle) {
  const std::vector<vh::CycleRecord> r = records(5);
  std::ostringstream s;
  vh::write_dump_csv(r.data(), 5, s);
  std::istringstream in(s.str());
  std::string line;
  std::vector<std::string> lines;
  while (std::getline(in, line)) lines.push_back(line);
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(lines[0].rfind("cycle,release_ns,latency_ns,tet_ns,plant_ns,response_ns,end_ns,skipped,torque0", 0), 0u);
  EXPECT_EQ(lines[3], "2,200000,1002,0,0,0,0,0,0,0,1,0,0,0,0,0,0,0,1");
}

TEST(Dump, NpyHeaderIsAlignedAndTheRowsFollow) {
  const std::vector<vh::CycleRecord> r = records(3);
  std::ostringstream s;
  vh::write_dump_npy(r.data(), 3, s);
  const std::string bytes = s.str();
  const std::string header = vh::npy_header(3);
  ASSERT_EQ(bytes.compare(0, 8, std::string("\x93NUMPY\x01\x00", 8)), 0);
  EXPECT_EQ(header.size() % 64, 0u);
  const std::size_t dict_len = static_cast<unsigned char>(header[8]) + 256u * static_cast<unsigned char>(header[9]);
  EXPECT_EQ(dict_len + 10, header.size());
  EXPECT_EQ(header.back(), '\n');
  EXPECT_NE(header.find("'shape': (3,)"), std::string::npos);
  EXPECT_NE(header.find("('torque', '<f4', (4,))"), std::string::npos);
  constexpr std::size_t kRow = 8 + 6 * 4 + 16 + 16 + 2 + 1 + 1;
  EXPECT_EQ(bytes.size(), header.size() + 3 * kRow);
  std::int64_t release = 0;
  std::memcpy(&release, bytes.data() + header.size() + kRow, sizeof release);
  EXPECT_EQ(release, 100'000);
}
