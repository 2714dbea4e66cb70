#include <veloce/harness/dump.hpp>

#include <cstring>

namespace veloce::harness {

namespace {

bool ends_with(const std::string& s, const char* suffix) {
  const std::size_t n = std::strlen(suffix);
  return s.size() > n && s.compare(s.size() - n, n, suffix) == 0;
}

// The columns of both formats, in CycleRecord order. The NPY dtype is packed (no padding):
// the rows are written field by field, never as raw structs.
constexpr const char* kNpyDescr =
    "[('release_ns', '<i8'), ('latency_ns', '<i4'), ('tet_ns', '<i4'), ('plant_ns', '<i4'), "
    "('response_ns', '<i4'), ('end_ns', '<i4'), ('skipped', '<i4'), ('torque', '<f4', (4,)), "
    "('q', '<f4', (4,)), ('iterations', '<i2'), ('status', 'u1'), ('flags', 'u1')]";
constexpr std::size_t kNpyRowBytes = 8 + 6 * 4 + 16 + 16 + 2 + 1 + 1;

template <class T>
char* put(char* p, T v) {
  std::memcpy(p, &v, sizeof v);  // x86-64 and aarch64 are little-endian, as '<' says
  return p + sizeof v;
}

}  // namespace

bool dump_format_for(const std::string& path, DumpFormat& format) noexcept {
  if (ends_with(path, ".csv")) {
    format = DumpFormat::kCsv;
    return true;
  }
  if (ends_with(path, ".npy")) {
    format = DumpFormat::kNpy;
    return true;
  }
  return false;
}

void write_dump_csv(const CycleRecord* records, long count, std::ostream& out) {
  const std::streamsize precision = out.precision(9);  // a float's every digit
  out << "cycle,release_ns,latency_ns,tet_ns,plant_ns,response_ns,end_ns,skipped,"
         "torque0,torque1,torque2,torque3,q0,q1,q2,q3,iterations,status,flags\n";
  for (long k = 0; k < count; ++k) {
    const CycleRecord& r = records[k];
    out << k << ',' << r.release_ns << ',' << r.latency_ns << ',' << r.tet_ns << ',' << r.plant_ns << ','
        << r.response_ns << ',' << r.end_ns << ',' << r.skipped;
    for (float t : r.torque) out << ',' << t;
    for (float q : r.q) out << ',' << q;
    out << ',' << r.iterations << ',' << static_cast<int>(r.status) << ',' << static_cast<int>(r.flags) << '\n';
  }
  out.precision(precision);
}

std::string npy_header(long count) {
  std::string dict = std::string("{'descr': ") + kNpyDescr + ", 'fortran_order': False, 'shape': (" +
                     std::to_string(count) + ",), }";
  // Format 1.0: magic (6) + version (2) + length (2) + dict, padded with spaces and ending
  // in a newline so that the data starts at a multiple of 64 bytes.
  const std::size_t unpadded = 10 + dict.size() + 1;
  dict.append((64 - unpadded % 64) % 64, ' ');
  dict += '\n';
  std::string header("\x93NUMPY\x01\x00", 8);
  const std::size_t len = dict.size();
  header += static_cast<char>(len & 0xff);
  header += static_cast<char>((len >> 8) & 0xff);
  return header + dict;
}

void write_dump_npy(const CycleRecord* records, long count, std::ostream& out) {
  const std::string header = npy_header(count);
  out.write(header.data(), static_cast<std::streamsize>(header.size()));
  char row[kNpyRowBytes];
  for (long k = 0; k < count; ++k) {
    const CycleRecord& r = records[k];
    char* p = row;
    p = put(p, r.release_ns);
    for (std::int32_t v : {r.latency_ns, r.tet_ns, r.plant_ns, r.response_ns, r.end_ns, r.skipped}) p = put(p, v);
    for (float t : r.torque) p = put(p, t);
    for (float q : r.q) p = put(p, q);
    p = put(p, r.iterations);
    p = put(p, r.status);
    put(p, r.flags);
    out.write(row, sizeof row);
  }
}

}  // namespace veloce::harness
