#include "ik/shape_fit.h"

#include <gtest/gtest.h>

#include "phantom/phantom_patient.h"
#include "test_support.h"

namespace spine {
namespace {

// A noise-free phantom's landmarks are a uniformly scaled mean vertebra but
// for the pedicles' fixed 4 mm setback behind the body (LandmarksFromFrame):
// the fit finds the phantom's size scale within 1% and leaves a residual of
// that setback's unscaled part, about 0.1 mm.
TEST(ShapeFit, RecoversTheSizeScaleOfANoiseFreePhantom) {
  PhantomOptions o;
  o.seed = 17;
  o.landmark_noise_sd_m = 0.0;
  const Phantom ph = MakePhantom(o, testing::Table1(), testing::Morphometry());
  TemplateMeshOptions mesh;
  mesh.grid_spacing_m = 4e-3;  // coarse: the test is about placement
  const ShapeFitResult fit = FitVertebraTemplates(ph.patient, testing::Morphometry(), mesh);
  for (Level v = 0; v < kNumVertebrae; ++v) {
    EXPECT_NEAR(fit.scale[v], ph.truth.spec.size_scale, 0.01 * ph.truth.spec.size_scale)
        << LevelName(v);
    EXPECT_LT(fit.landmark_rms_m[v], 0.3e-3) << LevelName(v);
    EXPECT_TRUE(CalcMeshTopology(fit.meshes_V[v]).IsClosedOrientedManifold()) << LevelName(v);
  }
  // With 0.5 mm landmark noise the residual is of that order.
  o.landmark_noise_sd_m = 0.5e-3;
  const Phantom noisy = MakePhantom(o, testing::Table1(), testing::Morphometry());
  const ShapeFitResult noisy_fit =
      FitVertebraTemplates(noisy.patient, testing::Morphometry(), mesh);
  for (Level v = 0; v < kNumVertebrae; ++v) {
    EXPECT_LT(noisy_fit.landmark_rms_m[v], 2e-3) << LevelName(v);
    EXPECT_NEAR(noisy_fit.scale[v], noisy.truth.spec.size_scale, 0.1) << LevelName(v);
  }
}

}  // namespace
}  // namespace spine
