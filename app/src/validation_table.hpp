#pragma once
// The [validation] table of a campaign case: the thresholds `pararom validate` judges each ROM
// by. Parsed where the campaign is parsed (so a misspelt key fails `generate` at once) and again
// by `validate` from the case text stored in the dataset.

#include <string>

#include "rom/validation.hpp"
#include "toml_reader.hpp"

namespace app {

inline rom::ValidationThresholds parse_validation_table(const toml::table& root,
                                                        const std::string& source) {
  using namespace toml_reader;
  rom::ValidationThresholds t;
  TableReader v = table(root, "validation", source, false,
                        {"c_n_nrmse_percent", "c_a_nrmse_percent", "theta_nrmse_percent",
                         "phase_error_deg", "amplitude_error_percent", "period_error_percent",
                         "damping_ratio_error", "verdict_tolerance", "required_models"});
  t.c_n_nrmse_percent = v.number_or("c_n_nrmse_percent", t.c_n_nrmse_percent, kNonNegative, "%");
  t.c_a_nrmse_percent = v.number_or("c_a_nrmse_percent", t.c_a_nrmse_percent, kNonNegative, "%");
  t.theta_nrmse_percent =
      v.number_or("theta_nrmse_percent", t.theta_nrmse_percent, kNonNegative, "%");
  t.phase_error_deg = v.number_or("phase_error_deg", t.phase_error_deg, kNonNegative, "deg");
  t.amplitude_error_percent =
      v.number_or("amplitude_error_percent", t.amplitude_error_percent, kNonNegative, "%");
  t.period_error_percent =
      v.number_or("period_error_percent", t.period_error_percent, kNonNegative, "%");
  t.damping_ratio_error =
      v.number_or("damping_ratio_error", t.damping_ratio_error, kNonNegative, "");
  t.verdict_tolerance = v.number_or("verdict_tolerance", t.verdict_tolerance, kPositive, "");
  if (const auto* node = root["validation"]["required_models"].node()) {
    const auto* array = node->as_array();
    const auto fail = [&] {
      throw CaseError(
          fmt::format("{}:{}: [validation] required_models: expected a list of "
                      "\"quasi-steady\", \"frequency-domain\", \"indicial\"",
                      source, node->source().begin.line));
    };
    if (array == nullptr) fail();
    t.required_models.clear();
    for (const auto& element : *array) {
      const auto* s = element.as_string();
      if (s == nullptr || (s->get() != "quasi-steady" && s->get() != "frequency-domain" &&
                           s->get() != "indicial")) {
        fail();
      }
      t.required_models.push_back(s->get());
    }
  }
  return t;
}

}  // namespace app
