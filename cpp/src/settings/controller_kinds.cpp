#include <veloce/settings/controller_kinds.hpp>

#include <cctype>

namespace veloce::settings {

const std::vector<ControllerKindInfo>& controller_kinds() {
  using K = ControllerKind;
  static const std::vector<ControllerKindInfo> kinds = {
      {"none", K::kNone, "", "the baseline, an empty controller and no plant: the OS floor of this loop", "Baseline (none)",
       "", ""},
      {"pd", K::kPd, "", "the joint-space PD", "Standard PD", "PD", "PdSettings"},
      {"pd_ff", K::kPdFeedforward, "", "PD plus inverse-dynamics feedforward", "PD + feedforward", "PDFeedforward",
       "PdFeedforwardSettings"},
      {"exfast", K::kExFast, "", "the Ex-Fast NMPC-PD", "Ex-Fast NMPC-PD", "ExFastNmpcPd", "ExFastSettings"},
      {"exfast_ff", K::kExFast, "reference_feedforward=true", "exfast with the reference feedforward",
       "Ex-Fast NMPC-PD + feedforward", "ExFastNmpcPd", "ExFastSettings"},
      {"pd_observer", K::kExFast, "nmpc=false", "exfast without the NMPC term", "PD on observer (no NMPC)",
       "ExFastNmpcPd", "ExFastSettings"},
      {"nlopt", K::kNlopt, "", "the parameterized NMPC-PD solved by NLopt; NLopt allocates inside its solves",
       "NLopt parameterized NMPC-PD", "NloptParameterizedNmpc", "NloptNmpcSettings"},
      {"classical", K::kClassical, "", "the classical NMPC solved by NLopt; NLopt allocates inside its solves",
       "Classical NMPC", "ClassicalNmpc", "ClassicalNmpcSettings"},
  };
  return kinds;
}

const std::vector<std::pair<const char*, const char*>>& controller_kind_aliases() {
  static const std::vector<std::pair<const char*, const char*>> aliases = {
      {"ablation", "pd_observer"}, {"pd-observer", "pd_observer"}, {"ex-fast", "exfast"},
      {"ex_fast", "exfast"},       {"exfastnmpcpd", "exfast"},     {"classical_nmpc", "classical"},
      {"pd-ff", "pd_ff"},          {"pdff", "pd_ff"},              {"pd_feedforward", "pd_ff"},
      {"pdfeedforward", "pd_ff"},
  };
  return aliases;
}

const ControllerKindInfo* find_controller_kind(const std::string& name) {
  // Stripped, lower case.
  std::size_t b = 0, e = name.size();
  while (b < e && std::isspace(static_cast<unsigned char>(name[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(name[e - 1]))) --e;
  std::string k;
  for (std::size_t i = b; i < e; ++i) k += static_cast<char>(std::tolower(static_cast<unsigned char>(name[i])));
  for (const auto& [alias, canonical] : controller_kind_aliases()) {
    if (k == alias) k = canonical;
  }
  for (const ControllerKindInfo& info : controller_kinds()) {
    if (k == info.name) return &info;
  }
  return nullptr;
}

std::string controller_kind_list(bool with_none) {
  std::string s;
  for (const ControllerKindInfo& info : controller_kinds()) {
    if (!with_none && info.kind == ControllerKind::kNone) continue;
    s += (s.empty() ? "" : ", ") + std::string(info.name);
  }
  return s;
}

}  // namespace veloce::settings
