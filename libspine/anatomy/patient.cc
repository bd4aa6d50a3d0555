#include "anatomy/patient.h"

namespace spine {

std::string SideName(Side side) { return side == Side::kLeft ? "left" : "right"; }

std::vector<Eigen::Vector3d*> ReconstructionPoints(Patient* patient) {
  std::vector<Eigen::Vector3d*> points;
  for (VertebraLandmarks& v : patient->vertebrae) {
    for (Eigen::Vector3d* p : LandmarkPoints(v)) points.push_back(p);
  }
  for (Eigen::Vector3d* p : PelvisPoints(patient->pelvis)) points.push_back(p);
  return points;
}

}  // namespace spine
