#pragma once
//! The one exception type of veloce-rt, thrown only outside the real-time path:
//! construction, validation and the throwing convenience wrappers used by Python.

#include <cstdint>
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

//! The tag of a constructor whose settings its owner has validated (as part of the owner's
//! settings tree): it skips its own check, so that one construction validates once
//! (docs/architecture.md). The public constructors without it validate.
struct Prevalidated {
  explicit constexpr Prevalidated() = default;
};

//! Throws InvalidArgument("<what>: <error>") unless error is empty; counts the validation.
//! Every constructor's check of its settings goes through here.
void require_valid(const std::string& error, const char* what);

//! The settings, after require_valid(settings.validation_error(), what): for a constructor's
//! member initializer, so that nothing is built from settings not yet checked.
template <class Settings>
const Settings& validated(const Settings& settings, const char* what) {
  require_valid(settings.validation_error(), what);
  return settings;
}

//! How many settings validations require_valid has run in this process: tests prove
//! "validation runs once per construction" with it.
std::uint64_t settings_validations() noexcept;

//! "<name>.<error>" of the first part with an error, or empty: how a settings struct made of
//! settings structs reports the first problem with the field's full path.
std::string first_part_error(std::initializer_list<SettingsPart> parts);

//! Throws InvalidArgument("<what>: <status text>") unless status is kOk.
void throw_if_error(ModelStatus status, const std::string& what);

}  // namespace veloce
