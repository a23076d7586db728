#include "system/Geodesy.h"

#include <gtest/gtest.h>

namespace autowpt {
namespace {

TEST(Geodesy, MeasuresADegreeOfLatitudeAsTheWgs84MeridianArc) {
  // At 28.185° N one degree of latitude spans ≈ 110 800 m on the WGS84 ellipsoid; 0.001° ≈ 110.8 m.
  const GeoPoint origin{28.185, 112.936};
  const Point north = geodesy::toLocal({28.186, 112.936}, origin);
  EXPECT_NEAR(north.x, 0.0, 1e-3);
  EXPECT_NEAR(north.y, 110.80, 0.05);
  // One thousandth of a degree of longitude: ≈ 111.32 km · cos(28.185°) / 1000 ≈ 98.2 m.
  const Point east = geodesy::toLocal({28.185, 112.937}, origin);
  EXPECT_NEAR(east.x, 98.21, 0.1);
  EXPECT_NEAR(east.y, 0.0, 0.01);
}

TEST(Geodesy, FromLocalInvertsToLocal) {
  const GeoPoint origin{28.185, 112.936};
  for (Point p : {Point{0, 0}, Point{1500, -2600}, Point{-3000, 4000}, Point{20000, 15000}}) {
    const Point back = geodesy::toLocal(geodesy::fromLocal(p, origin), origin);
    EXPECT_NEAR(back.x, p.x, 1e-3);
    EXPECT_NEAR(back.y, p.y, 1e-3);
  }
}

}  // namespace
}  // namespace autowpt
