#pragma once
//! The one exception type of veloce-rt, thrown only outside the real-time path:
//! construction, validation and the throwing convenience wrappers used by Python.

#include <initializer_list>
#include <stdexcept>
#include <string>

#include <veloce/status.hpp>

namespace veloce {

//! A bad argument: invalid parameters or settings, or an input the model rejects.
//! The message names the argument and the problem. Python sees it as ValueError.
class InvalidArgument : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

//! One part of a settings struct and its validation_error().
struct SettingsPart {
  const char* name;
  std::string error;
};

//! "<name>.<error>" of the first part with an error, or empty: how a settings struct made of
//! settings structs reports the first problem with the field's full path.
std::string first_part_error(std::initializer_list<SettingsPart> parts);

//! Throws InvalidArgument("<what>: <status text>") unless status is kOk.
void throw_if_error(ModelStatus status, const std::string& what);

}  // namespace veloce
