#include "ik/window_ik_objective.h"

#include <cmath>

namespace spine {
namespace {
constexpr int kN = kNumIkVariables;
constexpr int kBlockEntries = kN * (kN + 1) / 2;
}  // namespace

IkWindowObjective::IkWindowObjective(const AvatarModel& model) : model_(model) {}
IkWindowObjective::~IkWindowObjective() = default;

void IkWindowObjective::SetWindow(const std::vector<const MarkerFrame*>& frames,
                                  const std::vector<double>& weights, double lambda_m2_per_J,
                                  const std::vector<double>& link_weights,
                                  const Eigen::Isometry3d& X_G_P0) {
  num_frames_ = static_cast<int>(frames.size());
  while (static_cast<int>(frames_.size()) < num_frames_)
    frames_.push_back(std::make_unique<MarkerIkObjective>(model_));
  for (int t = 0; t < num_frames_; ++t) {
    frames_[t]->SetFrame(*frames[t], weights, lambda_m2_per_J);
    frames_[t]->SetPelvisBase(X_G_P0);
    frames_[t]->SetTemporalPrior(Eigen::VectorXd(), 0.0);
  }
  links_ = link_weights;
  links_.resize(std::max(0, num_frames_ - 1), 0.0);
  anchor_weight_ = 0.0;
  gradient_valid_ = false;
}

void IkWindowObjective::SetAnchor(const AvatarPose& anchor, double weight) {
  x_anchor_ = frames_[0]->Pack(anchor);
  anchor_weight_ = weight;
  gradient_valid_ = false;
}

Eigen::VectorXd IkWindowObjective::Pack(const std::vector<AvatarPose>& poses) const {
  Eigen::VectorXd x(num_variables());
  for (int t = 0; t < num_frames_; ++t) x.segment<kN>(kN * t) = frames_[t]->Pack(poses[t]);
  return x;
}

AvatarPose IkWindowObjective::Unpack(const Eigen::VectorXd& x, int t) const {
  return frames_[t]->Unpack(x.segment<kN>(kN * t));
}

double IkWindowObjective::LinkCost(const Eigen::VectorXd& x, int t) const {
  if (t < 1)
    return anchor_weight_ > 0.0 ? anchor_weight_ * (x.head<kN>() - x_anchor_).squaredNorm() : 0.0;
  return links_[t - 1] * (x.segment<kN>(kN * t) - x.segment<kN>(kN * (t - 1))).squaredNorm();
}

double IkWindowObjective::Evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* gradient) {
  double f = 0.0;
  if (gradient) gradient->setZero(num_variables());
  if (anchor_weight_ > 0.0) {
    const Eigen::Matrix<double, kN, 1> step = x.head<kN>() - x_anchor_;
    f += anchor_weight_ * step.squaredNorm();
    if (gradient) gradient->head<kN>() += 2.0 * anchor_weight_ * step;
  }
  for (int t = 0; t < num_frames_; ++t) {
    const Eigen::VectorXd xt = x.segment<kN>(kN * t);
    if (gradient) {
      f += frames_[t]->Evaluate(xt, &frame_gradient_);
      gradient->segment<kN>(kN * t) += frame_gradient_;
    } else {
      f += frames_[t]->Evaluate(xt);
    }
    if (t > 0) {
      const Eigen::Matrix<double, kN, 1> step = x.segment<kN>(kN * t) - x.segment<kN>(kN * (t - 1));
      f += links_[t - 1] * step.squaredNorm();
      if (gradient) {
        gradient->segment<kN>(kN * t) += 2.0 * links_[t - 1] * step;
        gradient->segment<kN>(kN * (t - 1)) -= 2.0 * links_[t - 1] * step;
      }
    }
  }
  // Evaluations without a gradient leave each frame's kept Jacobian alone.
  if (gradient) gradient_valid_ = true;
  return f;
}

int IkWindowObjective::num_hessian_entries() const {
  return num_frames_ * kBlockEntries + std::max(0, num_frames_ - 1) * kN;
}

void IkWindowObjective::HessianStructure(int* rows, int* cols) const {
  int k = 0;
  for (int t = 0; t < num_frames_; ++t) {
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j <= i; ++j, ++k) rows[k] = kN * t + i, cols[k] = kN * t + j;
    }
    if (t > 0) {
      for (int i = 0; i < kN; ++i, ++k) rows[k] = kN * t + i, cols[k] = kN * (t - 1) + i;
    }
  }
}

bool IkWindowObjective::CalcHessianAtLastGradient(double* values) {
  if (!gradient_valid_) return false;
  int k = 0;
  for (int t = 0; t < num_frames_; ++t) {
    if (!frames_[t]->CalcHessianAtLastGradient(&block_)) return false;
    const double prior =
        2.0 * ((t > 0 ? links_[t - 1] : anchor_weight_) + (t + 1 < num_frames_ ? links_[t] : 0.0));
    block_.diagonal().array() += prior;
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j <= i; ++j) values[k++] = block_(i, j);
    }
    if (t > 0) {
      for (int i = 0; i < kN; ++i) values[k++] = -2.0 * links_[t - 1];
    }
  }
  return true;
}

}  // namespace spine
