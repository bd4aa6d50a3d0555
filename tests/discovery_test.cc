#include "discovery/discover.h"

#include <gtest/gtest.h>

#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

// Every derivative the discovery fits give Ipopt, with all candidates on.
TEST(Discovery, VariantModelJacobianMatchesFiniteDifferences) {
  PhantomOptions o;
  o.seed = 5;
  const Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
  const SpineModel model = BuildSpineModel(ph.patient, testing::Table1(), testing::Morphometry());
  const auto library = CandidateEffects();
  std::vector<const Effect*> effects;
  for (const auto& e : library) {
    if (e->Applicable(ph.patient)) effects.push_back(e.get());
  }
  ObservationNoise noise;
  noise.amplitude_sd_rad = 0.01;  // amplitude offsets free, so their columns are checked too
  VariantModel variant(model, ph.patient, effects, noise);
  Eigen::VectorXd theta = variant.Initial();
  // 3 ln(alpha), 2 amplitude offsets (rad), then the effects.
  const double values[] = {0.3, -0.2, 0.5, 0.01, -0.015, 0.4, -0.3, 0.3, 0.1, 20.0};
  ASSERT_EQ(theta.size(), 10);
  for (int i = 0; i < theta.size(); ++i) theta[i] = values[i];
  for (Side side : {Side::kLeft, Side::kRight}) {
    Eigen::VectorXd r;
    Eigen::MatrixXd J;
    ASSERT_TRUE(variant.Evaluate(side, theta, &r, &J));
    for (int p = 0; p < theta.size(); ++p) {
      const double h = 1e-5 * std::max(1.0, std::abs(theta[p]));
      Eigen::VectorXd a = theta, b = theta, ra, rb;
      a[p] += h;
      b[p] -= h;
      ASSERT_TRUE(variant.Evaluate(side, a, &ra, nullptr));
      ASSERT_TRUE(variant.Evaluate(side, b, &rb, nullptr));
      const Eigen::VectorXd fd = (ra - rb) / (2 * h);
      // Central differences through warm-started solves converged to 1e-8
      // N*m: noise up to 1e-4 of the column (measured); a wrong derivative
      // is off by O(1) of it.
      EXPECT_LT((fd - J.col(p)).cwiseAbs().maxCoeff(), 1e-3 * std::max(1.0, J.col(p).cwiseAbs().maxCoeff()))
          << variant.ParameterNames()[p];
    }
  }
}

// A tilting pelvis, hidden in the truth, is named and the held-out gap
// shrinks by more than half.
TEST(Discovery, MobilePelvisIsNamedAndTheGapShrinks) {
  for (uint64_t seed : {200u, 201u}) {
    PhantomOptions o;
    o.seed = seed;
    o.effects = {HiddenEffect::kMobilePelvis};
    const Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
    const SpineModel model = BuildSpineModel(ph.patient, testing::Table1(), testing::Morphometry());
    const DiscoveryResult r = DiscoverMissingEffects(model, ph.patient);
    ASSERT_EQ(r.status, DiscoveryStatus::kCompleted) << r.message;
    ASSERT_FALSE(r.named_effects.empty()) << r.message;
    EXPECT_EQ(r.named_effects.front().name, "mobile_pelvis") << r.message;
    EXPECT_LT(r.gap_after.midpoint_rms_mm, 0.5 * r.gap_before.midpoint_rms_mm) << r.message;
    // The fitted tilt share is near the truth's 0.2.
    EXPECT_NEAR(r.named_effects.front().parameters[0], 0.2, 0.05) << r.message;
  }
}

TEST(Discovery, OneSidedDataIsReported) {
  Patient p = testing::StraightSpine();
  BendingMeasurement m;
  m.amplitude_rad = 0.2;
  p.left_bending = m;
  const SpineModel model = BuildSpineModel(p, testing::Table1(), testing::Morphometry());
  EXPECT_EQ(DiscoverMissingEffects(model, p).status, DiscoveryStatus::kNotEnoughData);
}

}  // namespace
}  // namespace spine
