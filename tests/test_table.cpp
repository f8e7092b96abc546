// Piecewise-linear tables (src/base/table.cpp): exact at and between knots, linear or constant
// beyond the ends, slopes of the interval, and integrals against trapezoid sums done by hand.
#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "base/table.hpp"

namespace psos {
namespace {

constexpr double kTol = 1e-12;

// y = 2x on [0, 1], then 2 - 2(x - 1) on [1, 3]: slopes 2 and -2, y(3) = -2.
Table tent() { return Table{{0.0, 1.0, 3.0}, {0.0, 2.0, -2.0}}; }

TEST(Table, ValuesAtTheKnotsAreTheTabulatedOnes) {
  const Table t = tent();
  for (std::size_t i = 0; i < t.x.size(); ++i) EXPECT_NEAR(t(t.x[i]), t.y[i], kTol) << i;
}

TEST(Table, ValuesBetweenKnotsLieOnTheStraightLineThroughThem) {
  const Table t = tent();
  EXPECT_NEAR(t(0.5), 1.0, kTol);
  EXPECT_NEAR(t(0.25), 0.5, kTol);
  EXPECT_NEAR(t(2.0), 0.0, kTol);
  EXPECT_NEAR(t(2.5), -1.0, kTol);
}

TEST(Table, LinearExtrapolationContinuesTheSlopeOfTheEndInterval) {
  const Table t = tent();
  EXPECT_NEAR(t(-1.0), -2.0, kTol);  // slope 2 of [0, 1]
  EXPECT_NEAR(t(5.0), -6.0, kTol);   // slope -2 of [1, 3]
  EXPECT_NEAR(t.slope(-1.0), 2.0, kTol);
  EXPECT_NEAR(t.slope(5.0), -2.0, kTol);
}

TEST(Table, ConstantExtrapolationHoldsTheEndValuesWithZeroSlope) {
  Table t = tent();
  t.extrapolate_linear = false;
  EXPECT_EQ(t(-1.0), 0.0);
  EXPECT_EQ(t(5.0), -2.0);
  EXPECT_EQ(t.slope(-1.0), 0.0);
  EXPECT_EQ(t.slope(5.0), 0.0);
  EXPECT_NEAR(t(0.5), 1.0, kTol);  // inside, still interpolated
  EXPECT_NEAR(t.slope(0.5), 2.0, kTol);
}

TEST(Table, SlopeIsThatOfTheIntervalAndAtAnInteriorKnotOfTheIntervalStartingThere) {
  const Table t = tent();
  EXPECT_NEAR(t.slope(0.5), 2.0, kTol);
  EXPECT_NEAR(t.slope(2.0), -2.0, kTol);
  EXPECT_NEAR(t.slope(1.0), -2.0, kTol);
  EXPECT_NEAR(t.slope(3.0), -2.0, kTol);  // the last knot closes the last interval
}

TEST(Table, SinglePointIsAConstantAndEmptyOrSingleHasZeroSlope) {
  const Table one{{1.0}, {4.0}};
  EXPECT_EQ(one(-10.0), 4.0);
  EXPECT_EQ(one(10.0), 4.0);
  EXPECT_EQ(one.slope(0.0), 0.0);
  EXPECT_NEAR(one.integral(0.0, 2.5), 10.0, kTol);
  EXPECT_EQ(Table{}.slope(0.0), 0.0);
  EXPECT_EQ(Table{}.integral(0.0, 1.0), 0.0);
  EXPECT_TRUE(Table{}.empty());
  EXPECT_FALSE(one.empty());
}

// A mismatched table is an error for its slope and integral too, even where one point is used.
TEST(Table, SlopeAndIntegralOfAMismatchedTableAreCheckErrorsNamingBothSizes) {
  const Table bad{{0.0, 1.0, 2.0}, {0.0, 1.0}};
  const Table single_x{{0.0}, {0.0, 1.0}};
  for (const auto& call : std::vector<std::function<void()>>{
           [&] { bad.slope(0.5); }, [&] { bad.integral(0.0, 1.0); },
           [&] { single_x.slope(0.0); }, [&] { single_x.integral(0.0, 1.0); }}) {
    try {
      call();
      ADD_FAILURE() << "expected a CheckError";
    } catch (const CheckError& e) {
      EXPECT_NE(std::string(e.what()).find("table sizes"), std::string::npos) << e.what();
    }
  }
}

TEST(Table, EvaluatingAnEmptyOrMismatchedTableIsACheckErrorNamingBothSizes) {
  try {
    Table{}(0.0);
    FAIL() << "expected a CheckError";
  } catch (const CheckError& e) {
    EXPECT_NE(std::string(e.what()).find("table sizes 0 and 0"), std::string::npos) << e.what();
  }
  try {
    Table{{0.0, 1.0, 2.0}, {0.0, 1.0}}(0.5);
    FAIL() << "expected a CheckError";
  } catch (const CheckError& e) {
    EXPECT_NE(std::string(e.what()).find("table sizes 3 and 2"), std::string::npos) << e.what();
  }
}

// By hand: [0, 3] = (0 + 2)/2 * 1 + (2 - 2)/2 * 2 = 1; [0.5, 2] = (1 + 2)/2 * 0.5 + (2 + 0)/2 * 1.
TEST(Table, IntegralEqualsTheTrapezoidSumByHand) {
  const Table t = tent();
  EXPECT_NEAR(t.integral(0.0, 3.0), 1.0, kTol);
  EXPECT_NEAR(t.integral(0.5, 2.0), 1.75, kTol);
  EXPECT_NEAR(t.integral(0.25, 0.75), 0.5, kTol);  // inside one interval: 1 * 0.5
  EXPECT_NEAR(t.integral(1.0, 1.0), 0.0, kTol);
}

TEST(Table, IntegralWithReversedBoundsIsTheNegative) {
  const Table t = tent();
  EXPECT_NEAR(t.integral(2.0, 0.5), -1.75, kTol);
  EXPECT_NEAR(t.integral(3.0, 0.0), -1.0, kTol);
}

// Beyond the ends: linear -> [-1, 0] = (-2 + 0)/2 * 1 = -1, [3, 5] = (-2 - 6)/2 * 2 = -8;
// constant -> [-1, 0] = 0 * 1 = 0, [3, 5] = -2 * 2 = -4.
TEST(Table, IntegralBeyondTheEndsFollowsTheExtrapolation) {
  Table t = tent();
  EXPECT_NEAR(t.integral(-1.0, 0.0), -1.0, kTol);
  EXPECT_NEAR(t.integral(3.0, 5.0), -8.0, kTol);
  EXPECT_NEAR(t.integral(-1.0, 5.0), -1.0 + 1.0 - 8.0, kTol);
  t.extrapolate_linear = false;
  EXPECT_NEAR(t.integral(-1.0, 0.0), 0.0, kTol);
  EXPECT_NEAR(t.integral(3.0, 5.0), -4.0, kTol);
  EXPECT_NEAR(t.integral(-1.0, 5.0), 0.0 + 1.0 - 4.0, kTol);
}

// A table of uneven knots against a midpoint sum of 200000 cells (error below 1e-9 for a
// piecewise-linear function: the midpoint rule is exact on every cell without a knot).
TEST(Table, IntegralIsAdditiveAndMatchesAFineMidpointSum) {
  const Table t{{-0.3, 0.1, 0.15, 0.9, 2.0}, {1.0, -4.0, 3.0, 0.5, 7.0}};
  const double a = -0.5, b = 2.4;
  const int n = 200000;
  const double h = (b - a) / n;
  double sum = 0.0;
  for (int i = 0; i < n; ++i) sum += t(a + (i + 0.5) * h) * h;
  EXPECT_NEAR(t.integral(a, b), sum, 1e-9);
  EXPECT_NEAR(t.integral(a, 0.12) + t.integral(0.12, b), t.integral(a, b), kTol);
}

}  // namespace
}  // namespace psos
