// The candidate effects (one class each; see effect.h). Each documents the
// residual signature it should explain.
#include <cmath>

#include "discovery/effect.h"

namespace spine {
namespace {

Eigen::VectorXd Scalar(double v) { return Eigen::VectorXd::Constant(1, v); }

// Gravity / axial preload: stiffness grows with the trunk weight carried,
// K_j x (1 + s w_j), w_j = share of the modelled vertebrae above unit j.
class PreloadStiffening : public Effect {
 public:
  std::string Name() const override { return "preload_stiffening"; }
  std::string Sentence() const override {
    return "The lower spine is stiffer than cadaver data say, as if loaded by body weight and muscles: "
           "bending happens higher up than the standard model predicts.";
  }
  std::string Signature() const override {
    return "lumbar over-bending and thoracic under-bending in both sides: midpoint residuals that grow "
           "caudally with opposite signs on left and right";
  }
  int NumParameters() const override { return 1; }
  Eigen::VectorXd Initial() const override { return Scalar(0.0); }
  Eigen::VectorXd Lower() const override { return Scalar(-0.5); }
  Eigen::VectorXd Upper() const override { return Scalar(3.0); }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset, VariantInputs* in) const override {
    for (int j = 0; j < kNumJoints; ++j) {
      const double w = (j + 1.0) / kNumVertebrae;
      const double f = 1.0 + theta[offset] * w;
      in->dlevel_factor[j] = in->dlevel_factor[j] * f;
      in->dlevel_factor[j][offset] += in->level_factor[j] * w;
      in->level_factor[j] *= f;
    }
  }
};

// Stiffness concentrated away from the apex: the units at apex +-1 of every
// segment scaled by a, the rest of the segment by b(a) so that the
// segment's series compliance sum(1/k) is unchanged (Perdriolle 1979).
class ApexConcentration : public Effect {
 public:
  std::string Name() const override { return "apex_concentration"; }
  std::string Sentence() const override {
    return "The curves bend mostly at their apex: the three units around each apex are more flexible "
           "than the rest of the curve.";
  }
  std::string Signature() const override {
    return "residual kinks of the endplate midpoints at the apices with a correct overall Ferguson angle";
  }
  int NumParameters() const override { return 1; }
  // Parameter: ln(a).
  Eigen::VectorXd Initial() const override { return Scalar(0.0); }
  Eigen::VectorXd Lower() const override { return Scalar(std::log(0.2)); }
  Eigen::VectorXd Upper() const override { return Scalar(std::log(2.0)); }
  void Apply(const SpineModel& model, const Eigen::VectorXd& theta, int offset, VariantInputs* in) const override {
    const double a = std::exp(theta[offset]);
    for (const auto& s : model.segments) {
      if (!s) continue;
      int n = 0, n_apex = 0;
      for (int j = s->upper_end; j < s->lower_end; ++j) {
        ++n;
        n_apex += std::abs(j + 0.5 - s->apex) <= 1.5;
      }
      const int n_rest = n - n_apex;
      for (int j = s->upper_end; j < s->lower_end; ++j) {
        const bool apex = std::abs(j + 0.5 - s->apex) <= 1.5;
        double f, df_du;
        if (apex) {
          f = a;
          df_du = a;
        } else {
          // b = n_rest / (n - n_apex / a); db/du = -n_rest n_apex / (a (n - n_apex/a)^2).
          const double d = n - n_apex / a;
          if (n_rest == 0 || d <= 0.05 * n_rest) continue;
          f = n_rest / d;
          df_du = -n_rest * (n_apex / a) / (d * d);
        }
        in->dlevel_factor[j] = in->dlevel_factor[j] * f;
        in->dlevel_factor[j][offset] += in->level_factor[j] * df_du;
        in->level_factor[j] *= f;
      }
    }
  }
};

// A sagittal factor beta on every unit: couples into the frontal plane
// through the kyphosis and lordosis.
class SagittalStiffness : public Effect {
 public:
  std::string Name() const override { return "sagittal_stiffness"; }
  std::string Sentence() const override {
    return "The spine's stiffness in flexion-extension differs from the standard values, which changes "
           "how the sagittal curves let the spine bend sideways.";
  }
  std::string Signature() const override {
    return "small frontal residuals in the kyphotic and lordotic regions, same sign on both sides";
  }
  int NumParameters() const override { return 1; }
  Eigen::VectorXd Initial() const override { return Scalar(0.0); }  // ln(beta)
  Eigen::VectorXd Lower() const override { return Scalar(std::log(0.2)); }
  Eigen::VectorXd Upper() const override { return Scalar(std::log(10.0)); }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset, VariantInputs* in) const override {
    const double b = std::exp(theta[offset]);
    in->dbeta = in->dbeta * b;
    in->dbeta[offset] += in->beta * b;
    in->beta *= b;
  }
};

// The pelvis tilts with the bending, so the radiograph's iliac reference
// turns: the spine really bends measured / (1 - k).
class MobilePelvis : public Effect {
 public:
  std::string Name() const override { return "mobile_pelvis"; }
  std::string Sentence() const override {
    return "The pelvis tilts during the bending test, so the spine actually bends more than the "
           "radiograph's amplitude says.";
  }
  std::string Signature() const override {
    return "every Ferguson change and midpoint displacement under-predicted by a common factor on both sides";
  }
  int NumParameters() const override { return 1; }
  Eigen::VectorXd Initial() const override { return Scalar(0.0); }
  Eigen::VectorXd Lower() const override { return Scalar(-0.3); }
  Eigen::VectorXd Upper() const override { return Scalar(0.6); }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset, VariantInputs* in) const override {
    const double k = theta[offset];
    const double s = 1.0 / (1.0 - k);
    in->damplitude_scale = in->damplitude_scale * s;
    in->damplitude_scale[offset] += in->amplitude_scale * s * s;
    in->amplitude_scale *= s;
  }
};

// Stiffening springs: M = (1 + c |r|^2) K r.
class NonlinearSpring : public Effect {
 public:
  std::string Name() const override { return "nonlinear_spring"; }
  std::string Sentence() const override {
    return "The discs stiffen as they bend: the more a level is already bent, the harder it resists, "
           "so large bends spread over more levels.";
  }
  std::string Signature() const override {
    return "residuals that grow with the bending amplitude, larger on the side that bends more";
  }
  int NumParameters() const override { return 1; }
  Eigen::VectorXd Initial() const override { return Scalar(0.0); }
  Eigen::VectorXd Lower() const override { return Scalar(0.0); }
  Eigen::VectorXd Upper() const override { return Scalar(400.0); }
  void Apply(const SpineModel&, const Eigen::VectorXd& theta, int offset, VariantInputs* in) const override {
    in->stiffening_per_rad2 += theta[offset];
    in->dstiffening[offset] += 1.0;
  }
};

// Marker effects need marker trials (spine-ik); bending radiographs cannot
// inform them.
class ScapularMarkerSliding : public Effect {
 public:
  std::string Name() const override { return "scapular_marker_sliding"; }
  std::string Sentence() const override {
    return "The skin markers near T4 ride on the shoulder blades and slide when the patient bends.";
  }
  std::string Signature() const override { return "T4 lateral marker residuals growing with the bending"; }
  int NumParameters() const override { return 1; }
  Eigen::VectorXd Initial() const override { return Scalar(0.0); }
  Eigen::VectorXd Lower() const override { return Scalar(0.0); }
  Eigen::VectorXd Upper() const override { return Scalar(1.0); }
  bool Applicable(const Patient&) const override { return false; }
  void Apply(const SpineModel&, const Eigen::VectorXd&, int, VariantInputs*) const override {}
};

}  // namespace

std::unique_ptr<Effect> MakePreloadStiffeningEffect() { return std::make_unique<PreloadStiffening>(); }
std::unique_ptr<Effect> MakeApexConcentrationEffect() { return std::make_unique<ApexConcentration>(); }
std::unique_ptr<Effect> MakeSagittalStiffnessEffect() { return std::make_unique<SagittalStiffness>(); }
std::unique_ptr<Effect> MakeMobilePelvisEffect() { return std::make_unique<MobilePelvis>(); }
std::unique_ptr<Effect> MakeNonlinearSpringEffect() { return std::make_unique<NonlinearSpring>(); }
std::unique_ptr<Effect> MakeScapularMarkerSlidingEffect() { return std::make_unique<ScapularMarkerSliding>(); }

}  // namespace spine
