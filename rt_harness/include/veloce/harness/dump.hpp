#pragma once
//! The per-cycle dump: every record as a CSV row or as one element of a NumPy structured
//! array (.npy, format 1.0, little-endian, fields in CycleRecord order).

#include <ostream>
#include <string>

#include <veloce/harness/cycle_record.hpp>

namespace veloce::harness {

enum class DumpFormat { kCsv, kNpy };

//! The format a path's extension asks for; false when it is neither .csv nor .npy.
bool dump_format_for(const std::string& path, DumpFormat& format) noexcept;

//! One header line, then one line per record; cycle numbers from 0.
void write_dump_csv(const CycleRecord* records, long count, std::ostream& out);

//! A NumPy .npy file of shape (count,) whose dtype names the CSV's columns.
void write_dump_npy(const CycleRecord* records, long count, std::ostream& out);

//! The NPY header (magic, version, length, dict padded to a multiple of 64 bytes).
std::string npy_header(long count);

}  // namespace veloce::harness
