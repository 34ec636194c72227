/// @file KernelsTest.cpp
/// @brief The written-out rounding of render/Kernels.h against the standard library's: every
/// sample's cell and fraction come from floorInt() and cellOf(), and a march's first position
/// from ceilWhole(), so they must equal std::floor and std::ceil exactly, on integers, on
/// either side of them by one ulp, on negative values and signed zeros, and on random values
/// (std::ceil's negative zero compares equal to the zero ceilWhole() gives there).

#include "scanvdb/render/Kernels.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

using namespace scanvdb::render::kernels;

namespace {

/// Values where rounding goes wrong if it goes wrong anywhere: whole numbers of both signs,
/// the next double on each side of them, halves, signed zeros, and the ends of int range.
std::vector<double> hardValues() {
    std::vector<double> v = {0.0, -0.0, 0.5, -0.5, 1e-300, -1e-300, 0.999999999999, -1e-12};
    for (double n : {1.0, 2.0, 7.0, 8.0, 9.0, 1023.0, 4096.0, 1e6, 2147483000.0}) {
        for (double s : {n, -n}) {
            v.push_back(s);
            v.push_back(std::nextafter(s, -std::numeric_limits<double>::infinity()));
            v.push_back(std::nextafter(s, std::numeric_limits<double>::infinity()));
            v.push_back(s + 0.5);
        }
    }
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> wide(-1e6, 1e6), narrow(-3.0, 3.0);
    for (int i = 0; i < 20000; ++i) {
        v.push_back(wide(rng));
        v.push_back(narrow(rng));
    }
    return v;
}

TEST(KernelsTest, FloorIntIsStdFloor) {
    for (double x : hardValues())
        ASSERT_EQ(double(floorInt(x)), std::floor(x)) << "x = " << x;
    EXPECT_EQ(floorInt(-2147483648.0), std::numeric_limits<int>::min());
    EXPECT_EQ(floorInt(2147483647.0), std::numeric_limits<int>::max());
}

TEST(KernelsTest, CeilWholeIsStdCeil) {
    for (double x : hardValues())
        ASSERT_EQ(ceilWhole(x), std::ceil(x)) << "x = " << x;
    // Past 2^52 every double is whole, up to the largest, and infinity stays itself.
    for (double x : {0x1p52, -0x1p52 - 2.0, 0x1p62 + 0x1p12, 1e300, -1e300})
        EXPECT_EQ(ceilWhole(x), std::ceil(x)) << "x = " << x;
    EXPECT_EQ(ceilWhole(std::numeric_limits<double>::infinity()),
              std::numeric_limits<double>::infinity());
    EXPECT_TRUE(std::isnan(ceilWhole(std::numeric_limits<double>::quiet_NaN())));
}

TEST(KernelsTest, CellOfIsTheFloorAndTheExactFraction) {
    const std::vector<double> v = hardValues();
    for (std::size_t i = 0; i + 2 < v.size(); i += 3) {
        if (std::abs(v[i]) > 1e7 || std::abs(v[i + 1]) > 1e7 || std::abs(v[i + 2]) > 1e7)
            continue; // index coordinates
        const openvdb::Vec3d p(v[i], v[i + 1], v[i + 2]);
        openvdb::Vec3d frac;
        const openvdb::Coord c = cellOf(p, frac);
        for (int a = 0; a < 3; ++a) {
            ASSERT_EQ(double(c[a]), std::floor(p[a])) << p;
            ASSERT_EQ(frac[a], p[a] - std::floor(p[a])) << p;
            // 1 itself only where p lies within an ulp below a whole number, as p - floor(p).
            ASSERT_GE(frac[a], 0.0) << p;
            ASSERT_LE(frac[a], 1.0) << p;
        }
    }
}

} // namespace
