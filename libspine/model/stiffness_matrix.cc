#include "model/stiffness_matrix.h"

#include <Eigen/Eigenvalues>

namespace spine {

Eigen::Matrix3d StiffnessMatrix(const StiffnessCoefficients& k, const ModulationFactors& f) {
  Eigen::Matrix3d K;
  K << f.alpha * k.Kxx, 0.0, k.Kzx,  //
      0.0, f.beta * k.Kyy, 0.0,      //
      k.Kxz, 0.0, f.delta * k.Kzz;
  return K;
}

bool IsStiffnessStable(const Eigen::Matrix3d& K) {
  const Eigen::Matrix3d S = 0.5 * (K + K.transpose());
  return Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(S).eigenvalues().minCoeff() > 0.0;
}

}  // namespace spine
