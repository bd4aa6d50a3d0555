#include "io/discovery_report.h"

#include <iomanip>
#include <sstream>

#include <nlohmann/json.hpp>

#include "io/internal/gap_json.h"
#include "io/internal/result_envelope.h"

namespace spine {

using nlohmann::json;

std::string DiscoveryResultToJson(const std::string& patient_id, const DiscoveryResult& r,
                                  const std::string& program_version) {
  json doc = ResultEnvelope("libspine-discover-result", 1, program_version, patient_id,
                            DiscoveryStatusName(r.status));
  doc["message"] = r.message;
  json named = json::array();
  for (const NamedEffect& e : r.named_effects) {
    named.push_back({{"name", e.name},
                     {"sentence", e.sentence},
                     {"signature", e.signature},
                     {"parameters", std::vector<double>(e.parameters.data(),
                                                        e.parameters.data() + e.parameters.size())},
                     {"score_chi2", e.score}});
  }
  doc["named_effects"] = named;
  doc["gap_before"] = GapJson(r.gap_before);
  doc["gap_after"] = GapJson(r.gap_after);
  doc["unexplained_residual"] = r.unexplained_residual;
  json rounds = json::array();
  for (const auto& round : r.rounds) {
    json candidates = json::array();
    for (const CandidateScore& c : round) {
      candidates.push_back({{"name", c.name},
                            {"applicable", c.applicable},
                            {"fitted", c.fitted},
                            {"heldout_chi2", c.heldout_chi2},
                            {"gain_chi2", c.gain},
                            {"dispersion", c.dispersion},
                            {"penalty_chi2", c.penalty},
                            {"score_chi2", c.score},
                            {"identifiable_from_one_patient", c.not_identifiable.empty()}});
      if (!c.not_identifiable.empty())
        candidates.back()["why_not_identifiable"] = c.not_identifiable;
    }
    rounds.push_back(candidates);
  }
  doc["candidate_scores"] = rounds;
  json params = json::object();
  for (size_t i = 0; i < r.parameter_names.size(); ++i)
    params[r.parameter_names[i]] = r.parameters[static_cast<int>(i)];
  doc["final_model_parameters"] = params;
  return doc.dump(2) + "\n";
}

std::string DiscoveryResidualsCsv(const DiscoveryResult& r) {
  std::ostringstream out;
  out << std::setprecision(8) << "side,kind,observable,unit,heldout_before,heldout_after\n";
  for (const ObservableResidual& o : r.residuals) {
    out << SideName(o.side) << ',' << o.label.kind << ',' << o.label.name << ','
        << o.label.unit_name << ',' << o.before << ',' << o.after << '\n';
  }
  return out.str();
}

}  // namespace spine
