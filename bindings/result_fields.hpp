#pragma once
//! The Python side of a result record (StepInfo, RunMetrics, TimeScalingStep/Metrics,
//! TrackingMetrics, ...): its dict and the docstring that lists the dict's keys, both generated
//! from the record's field list (veloce/field_list.hpp), never written by hand. A field added to
//! a record's list shows up in its dict, in the docstring and so in the stub (_core.pyi) with
//! no other edit (python/tests/test_result_fields.py).

#include <cctype>
#include <cstring>
#include <string>
#include <type_traits>

#include <pybind11/pybind11.h>

#include <veloce/field_list.hpp>
#include <veloce/run_metrics.hpp>

namespace veloce::bindings {

namespace py = pybind11;

//! How a dict spells an enum field: by its C++ spelling (enum_name: Controller.step()'s
//! "status": "ok", as the harness report) or as the Python enum (TimeScaling.advance()'s status).
enum class EnumAs { kName, kPython };

//! The Python name of an enum value: its spelling in upper case (ControllerStatus.MAX_ITERATIONS).
template <class E>
std::string python_enum_name(E value) {
  std::string s = enum_name(value);
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

//! A py::enum_ whose values are the enum's spellings (python_enum_name), as enum_names lists them.
template <class E>
py::enum_<E> def_enum_from_names(py::module_& m, const char* name, const char* doc) {
  py::enum_<E> e(m, name, doc);
  for (const auto& n : enum_names(E{})) e.value(python_enum_name(n.value).c_str(), n.value);
  return e;
}

namespace detail {

inline bool in_section(const FieldDoc& doc, const char* section) {
  if (section == nullptr || doc.section == nullptr) return section == doc.section;
  return std::strcmp(section, doc.section) == 0;
}

template <EnumAs kEnums>
struct ResultDictWriter {
  py::dict& d;
  const char* section;  // the FieldDoc::section written; nullptr: the main part
  template <class T>
  void operator()(const char* name, const T& member, const FieldDoc& doc) {
    if (in_section(doc, section)) d[py::str(name)] = value(member);
  }
  template <class T>
  static py::object value(const T& member) {
    if constexpr (std::is_enum_v<T>) {
      if constexpr (kEnums == EnumAs::kName) {
        return py::str(enum_name(member));
      } else {
        return py::cast(member);
      }
    } else if constexpr (std::is_same_v<T, std::array<int, kControllerStatusCount>>) {
      py::dict counts;  // the statuses that occurred, by ControllerStatus name
      for (const auto& n : enum_names(ControllerStatus{})) {
        const int c = member[static_cast<std::size_t>(n.value)];
        if (c > 0) counts[py::str(python_enum_name(n.value))] = c;
      }
      return std::move(counts);
    } else {
      return py::cast(member);  // double, int, long, bool
    }
  }
};

struct ResultDocWriter {
  std::string& s;
  const char* section;
  template <class T>
  void operator()(const char* name, const T&, const FieldDoc& doc) {
    if (in_section(doc, section)) s += std::string("\n  ") + name + ": " + doc.doc;
  }
};

struct NameCollector {
  py::list& names;
  template <class T>
  void operator()(const char* name, const T&, const FieldDoc&) {
    names.append(py::str(name));
  }
};

}  // namespace detail

//! The fields of `r` in `section` (nullptr: its main part) as a dict, by their list's names.
template <EnumAs kEnums = EnumAs::kPython, class R>
py::dict result_dict(const R& r, const char* section = nullptr) {
  py::dict d;
  visit_fields(r, detail::ResultDictWriter<kEnums>{d, section});
  return d;
}

//! "intro" followed by one line per key of result_dict<R>(r, section): "  name: doc".
template <class R>
std::string result_doc(const std::string& intro, const char* section = nullptr) {
  std::string s = intro;
  const R r{};
  visit_fields(r, detail::ResultDocWriter{s, section});
  return s;
}

//! Every field name of R's list, in order (every section).
template <class R>
py::tuple result_field_names() {
  py::list names;
  const R r{};
  visit_fields(r, detail::NameCollector{names});
  return py::tuple(names);
}

}  // namespace veloce::bindings
