#pragma once
// Patient-specific vertebra meshes (the 2023 paper's shape step, section
// 2.3): each template vertebra mesh is placed and scaled onto the patient's
// 3D reconstruction by the similarity transform (Umeyama, uniform scale)
// that best maps the template's six landmarks onto the patient's, in the
// vertebra's body frame V. docs/avatar.md.

#include <array>
#include <string>

#include "anatomy/morphometry.h"
#include "anatomy/patient.h"
#include "mesh/triangle_mesh.h"
#include "mesh/vertebra_template.h"

namespace spine {

struct ShapeFitResult {
  /// The patient's mesh of each vertebra in its body frame V, m.
  std::array<TriangleMesh, kNumVertebrae> meshes_V;
  std::array<double, kNumVertebrae> scale{};  ///< fitted uniform scale
  std::array<double, kNumVertebrae>
      landmark_rms_m{};  ///< residual of the 6 landmarks after the fit
};

/// Fits every level's template (GenerateVertebraTemplate with `options`) to
/// the patient's landmarks. @throws InputError on degenerate landmarks.
ShapeFitResult FitVertebraTemplates(const Patient& patient, const MorphometryTable& morphometry,
                                    const TemplateMeshOptions& options = {});

}  // namespace spine
