// Does a second bending position per side make the stiffness effects of
// spine-discover identifiable? (docs/discovery.md, "Identifiability".)
//
//   bench_identifiability [SEEDS=10] [--fraction F=0.5]... [--first-seed 200] [--scale S=1]
//
// For each stiffness effect hidden alone in an ideal phantom (no noise, no
// perturbed joints, no per-level jitter: the truth is the model plus the
// effect) and a model whose geometry is exact, the in-sample chi^2 that the
// effect's candidate removes from the baseline's best fit (three segment
// factors), in units of the measurement SDs: the noncentrality of its gain.
// Once with the two bending radiographs (left and right at the patient's
// amplitudes), once adding further positions per side at F times those
// amplitudes (every --fraction given; 0.5 if none), simulated from the same
// truth with radiograph-quality measurements. The last two columns give the
// effect's raw size: how far it moves the truth's Ferguson angles and
// vertebrae against the same truth (same alphas) without it.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "core/units.h"
#include "discovery/effect.h"
#include "discovery/variant_model.h"
#include "io/tables.h"
#include "model/spine_model.h"
#include "phantom/phantom_patient.h"
#include "summary_stats.h"

namespace {

// Minimum over theta of the summed squared normalised residuals of every
// side of every patient, with `effects` added to the model (NaN if the fit
// failed).
double BestChi2(const spine::SpineModel& model, const std::vector<const spine::Patient*>& patients,
                const std::vector<const spine::Effect*>& effects) {
  const spine::VariantFit fit = spine::FitVariantModel(model, patients, effects);
  if (!fit.succeeded) std::fprintf(stderr, "fit failed: %s\n", fit.message.c_str());
  return fit.succeeded ? fit.chi2 : std::nan("");
}

}  // namespace

int main(int argc, char** argv) {
  int seeds = 10, first_seed = 200;
  std::vector<double> fractions;
  double scale = 1.0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--fraction" && i + 1 < argc) {
      fractions.push_back(std::atof(argv[++i]));
    } else if (a == "--first-seed" && i + 1 < argc) {
      first_seed = std::atoi(argv[++i]);
    } else if (a == "--scale" && i + 1 < argc) {
      scale = std::atof(argv[++i]);
    } else if (!a.empty() && std::isdigit(static_cast<unsigned char>(a[0]))) {
      seeds = std::atoi(a.c_str());
    } else {
      std::fprintf(stderr,
                   "usage: bench_identifiability [SEEDS] [--fraction F] [--first-seed S] "
                   "[--scale S]\n");
      return 2;
    }
  }
  if (fractions.empty()) fractions.push_back(0.5);
  std::string fraction_list;
  for (double f : fractions) {
    if (!(f > 0.0 && f < 1.0)) {
      std::fprintf(stderr, "bench_identifiability: --fraction must be in (0, 1), got %g\n", f);
      return 2;
    }
    fraction_list += (fraction_list.empty() ? "" : ", ") + std::to_string(f).substr(0, 4);
  }
  const spine::StiffnessTable K = spine::LoadStiffnessTable(spine::DefaultStiffnessTablePath());
  const spine::MorphometryTable M = spine::LoadMorphometryTable(spine::DefaultMorphometryPath());
  const auto library = spine::CandidateEffects();
  std::printf(
      "Ideal phantoms, exact geometry, sizes x %.2f, further positions at %s of the amplitude.\n\n",
      scale, fraction_list.c_str());
  std::printf(
      "| hidden effect | seed | gain, one position per side | gain, %zu positions per side | "
      "largest Ferguson change by the effect at the same alpha, deg | largest vertebral "
      "displacement by it, mm |\n",
      fractions.size() + 1);
  std::printf("|---|---|---|---|---|---|\n");
  std::vector<std::string> summary;
  for (spine::HiddenEffect e :
       {spine::HiddenEffect::kPreloadStiffening, spine::HiddenEffect::kApexConcentration,
        spine::HiddenEffect::kSagittalStiffness, spine::HiddenEffect::kNonlinearSpring}) {
    const std::string name = spine::HiddenEffectName(e);
    const spine::Effect* candidate = spine::FindCandidate(library, name);
    if (!candidate) {
      std::fprintf(stderr, "bench_identifiability: no candidate named %s\n", name.c_str());
      return 1;
    }
    std::vector<double> one, two, raw_ferguson, raw_position;
    for (int s = 0; s < seeds; ++s) {
      spine::PhantomOptions o;
      o.seed = first_seed + s;
      o.effects = {e};
      o = spine::IdealPhantomOptions(spine::ScaleHiddenEffectSizes(o, scale));
      const spine::Phantom full = spine::MakePhantom(o, K, M);
      // The same truth (its alphas, clamped to the option's bounds against
      // rounding) bent to `fraction` of its amplitudes, with `effects`.
      const auto same_truth = [&](double fraction, std::vector<spine::HiddenEffect> effects) {
        spine::PhantomOptions po = o;
        po.effects = std::move(effects);
        po.alpha = full.truth.alpha;
        for (double& a : *po.alpha) a = std::clamp(a, 0.1, 10.0);
        po.amplitude_rad = {fraction * full.truth.amplitude_rad[0],
                            fraction * full.truth.amplitude_rad[1]};
        return spine::MakePhantom(po, K, M);
      };
      std::vector<spine::Phantom> partial;
      for (double f : fractions) partial.push_back(same_truth(f, o.effects));
      std::vector<const spine::Patient*> all = {&full.patient};
      for (const auto& p : partial) all.push_back(&p.patient);
      const spine::SpineModel model = spine::BuildSpineModel(full.patient, K, M, {});
      const double g1 =
          BestChi2(model, {&full.patient}, {}) - BestChi2(model, {&full.patient}, {candidate});
      const double g2 = BestChi2(model, all, {}) - BestChi2(model, all, {candidate});
      // The effect's raw size: the same truth (same alpha) without it.
      const spine::Phantom plain = same_truth(1.0, {});
      double dferguson = 0.0, dposition = 0.0;
      for (int side = 0; side < 2; ++side) {
        for (int k = 0; k < spine::kNumSegmentKinds; ++k) {
          if (full.truth.ferguson_rad[side][k] && plain.truth.ferguson_rad[side][k])
            dferguson = std::max(dferguson, std::abs(*full.truth.ferguson_rad[side][k] -
                                                     *plain.truth.ferguson_rad[side][k]));
        }
        for (int v = 0; v < spine::kNumVertebrae; ++v)
          dposition = std::max(dposition, (full.truth.bent_X_G_V[side][v].translation() -
                                           plain.truth.bent_X_G_V[side][v].translation())
                                              .norm());
      }
      raw_ferguson.push_back(spine::units::RadToDeg(dferguson));
      raw_position.push_back(spine::units::MToMm(dposition));
      one.push_back(g1);
      two.push_back(g2);
      std::printf("| %s | %d | %.1f | %.1f | %.2f | %.2f |\n", name.c_str(), first_seed + s, g1, g2,
                  raw_ferguson.back(), raw_position.back());
      std::fflush(stdout);
    }
    using spine::bench::MinMedianMax;
    const std::string line = "| " + name + " | " + MinMedianMax(one) + " | " + MinMedianMax(two) +
                             " | " + MinMedianMax(raw_ferguson) + " | " +
                             MinMedianMax(raw_position) + " |";
    summary.push_back(line);
  }
  std::printf(
      "\n| hidden effect | gain, one position per side (min / median / max) | %zu positions | "
      "largest Ferguson change at the same alpha, deg | largest vertebral displacement, mm |\n",
      fractions.size() + 1);
  std::printf("|---|---|---|---|---|\n");
  for (const auto& l : summary) std::printf("%s\n", l.c_str());
  return 0;
}
