#include "ik/shape_fit.h"

#include <cmath>

#include "anatomy/parametric_spine.h"
#include "anatomy/vertebral_frame.h"
#include "core/error.h"
#include "mesh/similarity_alignment.h"

namespace spine {
namespace {
Eigen::Matrix3Xd Columns(const VertebraLandmarks& lm) {
  Eigen::Matrix3Xd p(3, 6);
  p << lm.superior_endplate_centre, lm.inferior_endplate_centre, lm.pedicle_left_superior,
      lm.pedicle_left_inferior, lm.pedicle_right_superior, lm.pedicle_right_inferior;
  return p;
}
}  // namespace

ShapeFitResult FitVertebraTemplates(const Patient& patient, const MorphometryTable& morphometry,
                                    const TemplateMeshOptions& options) {
  ShapeFitResult out;
  for (Level v = 0; v < kNumVertebrae; ++v) {
    Eigen::Isometry3d X_GV;
    try {
      X_GV = CalcVertebralFrame(patient.vertebrae[v]);
    } catch (const std::invalid_argument& e) {
      throw InputError("patient", "vertebrae." + LevelName(v), e.what());
    }
    // The template and its landmarks in the template's own frame (= V of a
    // mean vertebra); the patient's landmarks in the patient's frame V.
    const Eigen::Matrix3Xd template_m =
        Columns(LandmarksFromFrame(Eigen::Isometry3d::Identity(), morphometry[v]));
    Eigen::Matrix3Xd patient_V(3, 6);
    const Eigen::Matrix3Xd patient_G = Columns(patient.vertebrae[v]);
    for (int i = 0; i < 6; ++i)
      patient_V.col(i) = X_GV.inverse() * Eigen::Vector3d(patient_G.col(i));
    const SimilarityTransform T = FitSimilarity(template_m, patient_V, true);
    out.scale[v] = T.scale;
    out.landmark_rms_m[v] =
        std::sqrt((T.Apply(template_m) - patient_V).colwise().squaredNorm().mean());
    out.meshes_V[v] = Transformed(GenerateVertebraTemplate(v, morphometry[v], options), T);
  }
  return out;
}

}  // namespace spine
