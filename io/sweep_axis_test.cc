#include "io/sweep_axis.h"

#include <string>

#include <gtest/gtest.h>

#include "io/units.h"

namespace sepsim::io {
namespace {

// A scenario with one hinge `h` written with the shorthand `release_angle: 20 deg`: its
// parameter is the first phase's angle condition.
std::optional<PathInfo> HingeLookup(const std::string& path) {
  if (path != "joints.h.phases[0].until[0].threshold") return std::nullopt;
  PathInfo info;
  info.dimension = dim::kAngle;
  info.nominal = 0.349;
  return info;
}

TEST(SweepAxis, ShorthandReleaseAngleNamesTheParameter) {
  std::string error;
  EXPECT_FALSE(ParseSweepAxis("joints.h.release_angle=10 deg:30 deg:10 deg", HingeLookup, &error));
  EXPECT_NE(error.find("'joints.h.release_angle' is not a parameter of the scenario"), std::string::npos)
      << error;
  EXPECT_NE(error.find("the shorthand release_angle is the parameter 'joints.h.phases[0].until[0].threshold'"),
            std::string::npos)
      << error;
  // No hint where the threshold is not a parameter either (another joint's name).
  EXPECT_FALSE(ParseSweepAxis("joints.k.release_angle=10 deg:30 deg:10 deg", HingeLookup, &error));
  EXPECT_EQ(error.find("shorthand"), std::string::npos) << error;
  // The path the hint names is accepted, in degrees.
  const std::optional<SweepAxis> a =
      ParseSweepAxis("joints.h.phases[0].until[0].threshold=10 deg:30 deg:10 deg", HingeLookup, &error);
  ASSERT_TRUE(a) << error;
  EXPECT_EQ(a->values, (std::vector<double>{10.0, 20.0, 30.0}));
  EXPECT_EQ(a->unit, "deg");
}

}  // namespace
}  // namespace sepsim::io
