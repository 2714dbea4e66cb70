#pragma once
//! What the settings reader reports about one bad entry: the key as the user typed it (the
//! Python/keyword spelling: "horizon", "cost.horizon", "lambda_") and why. The one place an
//! error of a settings table or spec is worded (docs/architecture.md, "Settings: one reader").

#include <string>
#include <vector>

namespace veloce::settings {

struct FieldError {
  std::string path;     //!< the key as typed (a spec's name, a TOML key; a sub-table's "cost.horizon")
  std::string message;  //!< "expected a whole number, got 2.5", "unknown name 'x'; valid names: ..."

  //! One line: "path: message"; a message that starts by naming the key itself ("unknown name
  //! 'x'; ...", "'x': expected NAME=VALUE") is given as it is.
  std::string text() const {
    const std::string quoted = "'" + path + "'";
    if (path.empty() || message.rfind(quoted, 0) == 0 || message.rfind("unknown name " + quoted, 0) == 0) return message;
    return path + ": " + message;
  }
};

using FieldErrors = std::vector<FieldError>;

//! The first error's text; "" when there is none.
inline std::string first_message(const FieldErrors& errors) { return errors.empty() ? std::string() : errors.front().text(); }

}  // namespace veloce::settings
