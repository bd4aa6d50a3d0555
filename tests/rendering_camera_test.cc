// Views and their orientation conventions (docs/rendering.md), framing.
#include <gtest/gtest.h>

#include "rendering/camera.h"

namespace spine {
namespace {

// Projection is exact linear algebra; 1e-9 px covers rounding only.
constexpr double kProjectionTolerance_px = 1e-9;

Eigen::AlignedBox3d Box(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return Eigen::AlignedBox3d(lo, hi);
}

Camera MakeView(ViewKind kind, int w = 400, int h = 600) {
  ViewOptions o;
  o.kind = kind;
  o.width_px = w;
  o.height_px = h;
  return MakeCamera(o, Box(Eigen::Vector3d(-0.1, -0.1, -0.3), Eigen::Vector3d(0.1, 0.1, 0.3)));
}

TEST(RenderCamera, CoronalIsPosteriorAnteriorWithPatientLeftOnImageLeft) {
  const Camera c = MakeView(ViewKind::kCoronal);
  EXPECT_LT(c.Project({0, 0.05, 0}).x(),
            c.Project({0, -0.05, 0}).x());  // +Y (left) on the image left
  EXPECT_LT(c.Project({0, 0, 0.1}).y(), c.Project({0, 0, -0.1}).y());  // Z up
  EXPECT_NEAR(c.Project({0.05, 0, 0}).x(), c.Project({-0.05, 0, 0}).x(), kProjectionTolerance_px);
  EXPECT_TRUE(c.ViewDirection().isApprox(Eigen::Vector3d::UnitX()));  // looking anteriorly
  EXPECT_LT(c.Depth({-0.05, 0, 0}), c.Depth({0.05, 0, 0}));           // posterior is nearer
}

TEST(RenderCamera, SagittalFromPatientLeftPutsAnteriorOnImageLeft) {
  const Camera c = MakeView(ViewKind::kSagittal);
  EXPECT_LT(c.Project({0.05, 0, 0}).x(), c.Project({-0.05, 0, 0}).x());
  EXPECT_LT(c.Project({0, 0, 0.1}).y(), c.Project({0, 0, -0.1}).y());
  EXPECT_TRUE(c.ViewDirection().isApprox(-Eigen::Vector3d::UnitY()));
}

TEST(RenderCamera, AxialFromAboveKeepsPatientLeftOnImageLeftAndAnteriorUp) {
  const Camera c = MakeView(ViewKind::kAxial);
  EXPECT_LT(c.Project({0, 0.05, 0}).x(), c.Project({0, -0.05, 0}).x());
  EXPECT_LT(c.Project({0.05, 0, 0}).y(), c.Project({-0.05, 0, 0}).y());
  EXPECT_TRUE(c.ViewDirection().isApprox(-Eigen::Vector3d::UnitZ()));
}

TEST(RenderCamera, PerspectiveShrinksWithDistance) {
  const Camera c = MakeView(ViewKind::kPerspective);
  EXPECT_FALSE(c.orthographic);
  const Eigen::Vector3d toward_eye = -c.ViewDirection();
  EXPECT_GT(c.PixelsPerMetre(0.1 * toward_eye), c.PixelsPerMetre(-0.1 * toward_eye));
  EXPECT_GT(toward_eye.z(), 0.0);  // from above
  EXPECT_LT(toward_eye.x(), 0.0);  // from posterior
  EXPECT_GT(toward_eye.y(), 0.0);  // from the patient's left
}

TEST(RenderCamera, AutomaticFramingKeepsEveryCornerInsideWithTheMargin) {
  for (ViewKind kind :
       {ViewKind::kCoronal, ViewKind::kSagittal, ViewKind::kAxial, ViewKind::kPerspective}) {
    ViewOptions o;
    o.kind = kind;
    o.width_px = 500;
    o.height_px = 700;
    o.margin_fraction = 0.1;
    const Eigen::AlignedBox3d box =
        Box(Eigen::Vector3d(-0.05, -0.12, -0.2), Eigen::Vector3d(0.08, 0.1, 0.25));
    const Camera c = MakeCamera(o, box);
    double min_x = 1e9, max_x = -1e9, min_y = 1e9, max_y = -1e9;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector2d p =
          c.Project(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i)));
      min_x = std::min(min_x, p.x());
      max_x = std::max(max_x, p.x());
      min_y = std::min(min_y, p.y());
      max_y = std::max(max_y, p.y());
      EXPECT_GT(c.Depth(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i))), c.near_m);
      EXPECT_LT(c.Depth(box.corner(static_cast<Eigen::AlignedBox3d::CornerType>(i))), c.far_m);
    }
    const double tol = 1e-6;
    EXPECT_GE(min_x, 0.1 * 500 - tol) << ViewName(kind);
    EXPECT_LE(max_x, 0.9 * 500 + tol) << ViewName(kind);
    EXPECT_GE(min_y, 0.1 * 700 - tol) << ViewName(kind);
    EXPECT_LE(max_y, 0.9 * 700 + tol) << ViewName(kind);
    if (c.orthographic) {
      // Tight on the limiting axis, centred on the other.
      const bool width_limited = std::abs(min_x - 50.0) < 1e-6;
      const bool height_limited = std::abs(min_y - 70.0) < 1e-6;
      EXPECT_TRUE(width_limited || height_limited) << ViewName(kind);
      EXPECT_NEAR(0.5 * (min_x + max_x), 250.0, 1e-6) << ViewName(kind);
      EXPECT_NEAR(0.5 * (min_y + max_y), 350.0, 1e-6) << ViewName(kind);
    }
  }
}

TEST(RenderCamera, CallerExtentFixesTheScale) {
  ViewOptions o;
  o.width_px = 400;
  o.height_px = 500;
  o.extent = ViewExtent{Eigen::Vector3d(0.0, 0.02, 0.1), 0.5};
  const Camera c = MakeCamera(
      o, Eigen::AlignedBox3d(Eigen::Vector3d(-0.1, -0.1, -0.1), Eigen::Vector3d(0.1, 0.1, 0.1)));
  EXPECT_NEAR(c.PixelsPerMetre(Eigen::Vector3d::Zero()), 1000.0, 1e-9);
  const Eigen::Vector2d centre = c.Project({0.0, 0.02, 0.1});
  EXPECT_NEAR(centre.x(), 200.0, kProjectionTolerance_px);
  EXPECT_NEAR(centre.y(), 250.0, kProjectionTolerance_px);
  const Eigen::Vector2d top = c.Project({0.0, 0.02, 0.35});
  EXPECT_NEAR(top.y(), 0.0, kProjectionTolerance_px);
}

TEST(RenderCamera, NamesAndValidation) {
  for (ViewKind kind :
       {ViewKind::kCoronal, ViewKind::kSagittal, ViewKind::kAxial, ViewKind::kPerspective}) {
    EXPECT_EQ(ParseView(ViewName(kind)), kind);
  }
  EXPECT_FALSE(ParseView("frontal"));
  ViewOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.width_px = 8;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("width_px"), std::string::npos);
  o = ViewOptions();
  o.margin_fraction = 0.5;
  EXPECT_FALSE(o.IsValid(&error));
  o = ViewOptions();
  o.extent = ViewExtent{Eigen::Vector3d::Zero(), -1.0};
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_THROW(MakeCamera(ViewOptions(), Eigen::AlignedBox3d()), std::invalid_argument);
}

}  // namespace
}  // namespace spine
