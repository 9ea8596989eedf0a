// The latent geometry against cases with known answers: Weiszfeld on collinear points and on
// iterates that land on data points, 1-D and sliced Wasserstein distances in closed form, and the
// anchor distances on hand-made geometries.
#include "eqbench/latent/geometry.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <vector>

namespace eqbench::latent {
namespace {

// Points on the x axis of the plane.
std::vector<double> OnXAxis(const std::vector<double>& xs) {
  std::vector<double> points;
  for (double x : xs) points.insert(points.end(), {x, 0.0});
  return points;
}

TEST(WeiszfeldTest, CollinearPointsGiveTheirMedian) {
  // The mean (2.8) is no data point; the median is 2.
  const WeiszfeldResult r = FermatWeberPoint(OnXAxis({0.0, 1.0, 2.0, 3.0, 8.0}), 2);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.point[0], 2.0, 1e-5);
  EXPECT_NEAR(r.point[1], 0.0, 1e-12);
}

TEST(WeiszfeldTest, AStartOnTheMedianDataPointStopsThere) {
  // The mean is the centre point, which is also the median: the pull of the others is zero.
  const std::vector<double> points = {-1, 0, 1, 0, 0, 0, 0, 1, 0, -1};
  const WeiszfeldResult r = FermatWeberPoint(points, 2);
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(r.on_data_point);
  EXPECT_EQ(r.point, (std::vector<double>{0.0, 0.0}));
  EXPECT_EQ(r.iterations, 0);
}

TEST(WeiszfeldTest, AnIterateOnADataPointThatIsNotTheMedianMovesOn) {
  // The mean 0 is the data point 0, but the median is 1 (sorted -4, 0, 1, 1, 2): the plain
  // iteration would divide by zero there; Vardi-Zhang steps off and stops on the double point 1.
  const WeiszfeldResult r = FermatWeberPoint(OnXAxis({-4.0, 0.0, 1.0, 1.0, 2.0}), 2);
  EXPECT_TRUE(r.converged);
  EXPECT_NEAR(r.point[0], 1.0, 1e-5);
  EXPECT_GT(r.iterations, 0);  // it did leave the start
  EXPECT_TRUE(std::isfinite(r.point[1]));
}

TEST(WeiszfeldTest, TheEquilateralTriangleGivesItsCentre) {
  const double h = std::sqrt(3.0) / 2.0;
  const WeiszfeldResult r = FermatWeberPoint(std::vector<double>{0.0, 0.0, 1.0, 0.0, 0.5, h}, 2);
  EXPECT_NEAR(r.point[0], 0.5, 1e-6);
  EXPECT_NEAR(r.point[1], h / 3.0, 1e-6);
}

TEST(WeiszfeldTest, AnOutlierMovesTheMedianLessThanTheMean) {
  std::vector<double> points = {0, 0, 1, 0, 0, 1, 1, 1, 1000, 1000};
  const WeiszfeldResult r = FermatWeberPoint(points, 2);
  EXPECT_LT(std::hypot(r.point[0] - 0.5, r.point[1] - 0.5), 1.0);  // the mean is at (200.4, 200.4)
}

TEST(WeiszfeldTest, BadInputIsRefused) {
  EXPECT_THROW(FermatWeberPoint(std::vector<double>{1.0, 2.0, 3.0}, 2), std::invalid_argument);
  EXPECT_THROW(FermatWeberPoint(std::vector<double>{}, 2), std::invalid_argument);
  EXPECT_THROW(FermatWeberPoint(std::vector<double>{1.0, std::nan("")}, 2), std::invalid_argument);
}

TEST(WassersteinTest, OneDimensionalClosedForms) {
  EXPECT_DOUBLE_EQ(Wasserstein2Squared1d({3.0}, {1.0}), 4.0);
  // Equal sizes: the sorted points pair up: (0-1)^2 + (2-3)^2 over 2, whatever the input order.
  EXPECT_DOUBLE_EQ(Wasserstein2Squared1d({2.0, 0.0}, {1.0, 3.0}), 1.0);
  // {0, 1} against {0}: half the mass moves by 1.
  EXPECT_DOUBLE_EQ(Wasserstein2Squared1d({0.0, 1.0}, {0.0}), 0.5);
  // {0, 1, 2} against {0, 3}: quantiles on (0,1/3),(1/3,1/2),(1/2,2/3),(2/3,1): 0, 1, 4, 1.
  EXPECT_NEAR(Wasserstein2Squared1d({0.0, 1.0, 2.0}, {0.0, 3.0}), (0.0 + 1.0 / 6 + 4.0 / 6 + 1.0 / 3), 1e-15);
}

TEST(SlicedWassersteinTest, TwoPointsOnTheCoordinateAxesGiveTheEuclideanDistanceOverRootL) {
  const std::vector<double> axes = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  EXPECT_NEAR(SlicedWasserstein2(axes, 3, std::vector<double>{1, 2, 3}, std::vector<double>{0, 0, 1}),
              std::sqrt((1.0 + 4.0 + 4.0) / 3.0), 1e-15);
}

TEST(SlicedWassersteinTest, InOneDimensionItIsTheWassersteinDistance) {
  const std::vector<double> a = {0.0, 1.0, 2.0};
  const std::vector<double> b = {0.0, 3.0};
  EXPECT_NEAR(SlicedWasserstein2(std::vector<double>{1.0}, 1, a, b), std::sqrt(Wasserstein2Squared1d(a, b)), 1e-15);
}

TEST(SlicedWassersteinTest, ATranslatedSetIsAtTheRmsOfItsProjectedShift) {
  const std::vector<double> u = RandomProjections(50, 4, 3);
  const std::vector<double> shift = {0.5, -1.0, 2.0, 0.25};
  std::vector<double> a = {0, 0, 0, 0, 1, 2, 3, 4, -1, 0.5, 0, 2};
  std::vector<double> b = a;
  for (std::size_t i = 0; i < b.size(); ++i) b[i] += shift[i % 4];
  double expected = 0.0;
  for (std::size_t j = 0; j < 50; ++j) {
    const double p =
        std::inner_product(shift.begin(), shift.end(), u.begin() + static_cast<std::ptrdiff_t>(4 * j), 0.0);
    expected += p * p / 50.0;
  }
  EXPECT_NEAR(SlicedWasserstein2(u, 4, a, b), std::sqrt(expected), 1e-12);
}

TEST(ProjectionsTest, UnitVectorsFixedByTheSeed) {
  const std::vector<double> a = RandomProjections(50, 11, 7);
  EXPECT_EQ(a, RandomProjections(50, 11, 7));
  EXPECT_NE(a, RandomProjections(50, 11, 8));
  for (std::size_t j = 0; j < 50; ++j) {
    double norm = 0.0;
    for (std::size_t k = 0; k < 11; ++k) norm += a[j * 11 + k] * a[j * 11 + k];
    EXPECT_NEAR(norm, 1.0, 1e-12);
  }
}

// A 2-D geometry with the anchor at (1, 0), the axes as projections and a diagonal covariance.
LatentGeometry HandMadeGeometry() {
  LatentGeometry g;
  g.dim = 2;
  g.anchor = {1.0, 0.0};
  g.projections = {1, 0, 0, 1};
  g.valid_covariance = {4.0, 0.0, 0.0, 1.0};
  g.mmd_reference = {1.0, 0.0, 1.0, 0.0};
  g.mmd_bandwidth = 1.0;
  return g;
}

TEST(AnchorDistanceTest, EveryDistanceOnAHandMadeGeometry) {
  const AnchorDistance d(HandMadeGeometry());
  const std::vector<float> x = {3.0f, 0.0f};
  EXPECT_NEAR(d.Sw2(x), 2.0 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(d.Euclidean(x), 2.0, 1e-12);
  EXPECT_NEAR(d.Cosine(x), 0.0, 1e-12);
  EXPECT_NEAR(d.Cosine(std::vector<float>{0.0f, 2.0f}), 1.0, 1e-12);
  EXPECT_NEAR(d.Mahalanobis(x), 1.0, 1e-5);  // a shift of 2 along a direction of variance 4
  EXPECT_NEAR(d.Mahalanobis(std::vector<float>{1.0f, 2.0f}), 2.0, 1e-5);  // the ridge
  // MMD: samples on the reference point are at distance 0; one step of h away it is
  // sqrt(1 + 1 - 2 exp(-1/2)).
  EXPECT_NEAR(d.Mmd(std::vector<float>{1, 0, 1, 0, 1, 0}), 0.0, 1e-7);
  EXPECT_NEAR(d.Mmd(std::vector<float>{2, 0}), std::sqrt(2.0 - 2.0 * std::exp(-0.5)), 1e-12);
  EXPECT_EQ(d(Distance::kEuclidean, x), d.Euclidean(x));
  EXPECT_THROW(d.Mmd({}), std::invalid_argument);
}

TEST(AnchorDistanceTest, AnInvalidGeometryIsRefused) {
  LatentGeometry g = HandMadeGeometry();
  g.projections = {2, 0};
  EXPECT_THROW(AnchorDistance{g}, std::invalid_argument);
  g = HandMadeGeometry();
  g.anchor = {1.0};
  EXPECT_THROW(AnchorDistance{g}, std::invalid_argument);
}

TEST(LatentGeometryTest, FromLatentsUsesOnlyTheValidOnes) {
  // Valid latents on the x axis around 2; an invalid one far away must not move the anchor.
  const std::vector<double> latents = {1, 0, 2, 0, 3, 0, 100, 100};
  const std::vector<unsigned char> valid = {1, 1, 1, 0};
  const LatentGeometry g = LatentGeometry::FromLatents(latents, 2, valid, 50, 256, 1);
  EXPECT_NEAR(g.anchor[0], 2.0, 1e-5);
  EXPECT_NEAR(g.anchor[1], 0.0, 1e-9);
  EXPECT_EQ(g.projections.size(), 100u);
  EXPECT_EQ(g.mmd_reference.size(), 6u);  // all three valid latents
  EXPECT_NEAR(g.valid_covariance[0], 1.0, 1e-12);
  EXPECT_NEAR(g.mmd_bandwidth, 1.0, 1e-12);  // median of the distances 1, 1, 2
  std::string error;
  EXPECT_TRUE(g.IsValid(&error)) << error;
  EXPECT_THROW(LatentGeometry::FromLatents(latents, 2, std::vector<unsigned char>(4, 0), 50, 256, 1),
               std::invalid_argument);
}

TEST(DistanceNamesTest, RoundTrip) {
  for (const std::string& name : DistanceNames()) EXPECT_EQ(DistanceName(*DistanceFromName(name)), name);
  EXPECT_FALSE(DistanceFromName("manhattan"));
}

}  // namespace
}  // namespace eqbench::latent
