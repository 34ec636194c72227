/// Conversion against independent truth: an analytic field written as a mosaic (with a
/// gutter) and as a stack, converted with anisotropic spacing, must come back with the
/// formula's values at the formula's world positions; the halo rule must keep trilinear
/// samples and gradients equal to a dense reference implementation.

#include <scanvdb/core/Error.h>
#include <scanvdb/io/MosaicReader.h>
#include <scanvdb/io/RawReader.h>
#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/io/StackReader.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/GridBuilder.h>

#include "support/ImageFixtures.h"
#include "support/TestSupport.h"

#include <openvdb/tools/Interpolation.h>

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <tuple>

using namespace scanvdb;
namespace fs = std::filesystem;

namespace {

constexpr int kNx = 37, kNy = 29, kNz = 19; // not multiples of 8: partial leaves at the edges

/// An asymmetric analytic field (no axis can be swapped or flipped unnoticed), 16-bit.
uint16_t field16(int i, int j, int k) {
    const double v = 0.5 + 0.3 * std::sin(0.21 * i + 0.05 * j * j / kNy) + 0.15 * j / kNy -
                     0.12 * std::cos(0.4 * k + 0.1 * i);
    return uint16_t(std::lround(std::clamp(v, 0.0, 1.0) * 65535.0));
}

void expectMatchesField(const openvdb::FloatGrid& grid, const openvdb::Vec3d& spacing,
                        const openvdb::Vec3d& origin) {
    auto acc = grid.getConstAccessor();
    for (int k = 0; k < kNz; ++k)
        for (int j = 0; j < kNy; ++j)
            for (int i = 0; i < kNx; ++i) {
                // The formula's world position of sample (i,j,k) and the grid's agree...
                const openvdb::Vec3d world =
                    origin + openvdb::Vec3d(i * spacing[0], j * spacing[1], k * spacing[2]);
                const openvdb::Vec3d idx = grid.worldToIndex(world);
                const openvdb::Coord c(int(std::lround(idx[0])), int(std::lround(idx[1])),
                                       int(std::lround(idx[2])));
                ASSERT_NEAR((idx - c.asVec3d()).length(), 0.0, 1e-9);
                // ...and the value there is the formula's, mapped by 1/65535.
                ASSERT_FLOAT_EQ(acc.getValue(c), float(field16(i, j, k) / 65535.0))
                    << "at " << i << "," << j << "," << k;
            }
}

} // namespace

TEST(GridBuilder, MosaicWithGutterMatchesFormulaAtWorldPositions) {
    test::ScratchDir dir("mosaic");
    const fs::path png = dir / "mosaic.png";
    test::writeMosaic16(png, kNx, kNy, kNz, /*cols=*/5, /*gutter=*/3, field16);

    io::MosaicLayout layout;
    layout.tileWidth = kNx;
    layout.tileHeight = kNy;
    layout.gutter = 3;
    layout.slices = kNz; // the last row of tiles is not full
    io::MosaicReader reader(png.string(), layout, io::ChannelChoice::Auto);
    EXPECT_EQ(reader.layout().columns, 5);
    EXPECT_EQ(reader.layout().rows, 4);

    volume::BuildOptions opt;
    opt.mapping = volume::defaultMapping(reader.info().type);
    opt.spacing = {0.5, 0.7, 2.5};
    opt.origin = {-10, 4, 100};
    auto grid = volume::buildGrid(reader, opt);
    EXPECT_EQ(grid->getName(), "density");
    EXPECT_EQ(grid->getGridClass(), openvdb::GRID_FOG_VOLUME);
    EXPECT_EQ(grid->activeVoxelCount(), openvdb::Index64(kNx) * kNy * kNz);
    expectMatchesField(*grid, opt.spacing, opt.origin);
}

TEST(GridBuilder, StackInNaturalOrderEqualsMosaic) {
    test::ScratchDir dir("stack");
    test::writeStack16(dir / "slices", "s", kNx, kNy, kNz, field16);
    io::SourceOptions so;
    so.inputs = {(dir / "slices").string()};
    auto source = io::openSource(so);
    EXPECT_EQ(source->info().nz, kNz);

    volume::BuildOptions opt;
    opt.mapping = volume::defaultMapping(source->info().type);
    opt.spacing = {1.0, 1.0, 3.0};
    auto grid = volume::buildGrid(*source, opt);
    expectMatchesField(*grid, opt.spacing, opt.origin);
}

TEST(GridBuilder, VdbRoundTripKeepsValuesTransformAndMetadata) {
    test::ScratchDir dir("roundtrip");
    const fs::path png = dir / "m.png";
    test::writeMosaic16(png, kNx, kNy, kNz, 4, 0, field16);
    io::MosaicLayout layout;
    layout.columns = 4;
    layout.rows = 5;
    layout.slices = kNz;
    io::MosaicReader reader(png.string(), layout, io::ChannelChoice::Auto);
    volume::BuildOptions opt;
    opt.mapping = volume::defaultMapping(reader.info().type);
    opt.spacing = {0.5, 0.7, 2.5};
    auto grid = volume::buildGrid(reader, opt);
    grid->insertMeta("source", openvdb::StringMetadata("m.png"));

    for (bool half : {false, true}) {
        grid->setSaveFloatAsHalf(half);
        const fs::path vdb = dir / (half ? "h.vdb" : "f.vdb");
        store::VdbWriteOptions wo;
        store::writeVdb(vdb, {grid}, openvdb::MetaMap(), wo);
        auto back = store::findFloatGrid(store::readVdb(vdb), "", vdb);
        ASSERT_TRUE(back);
        EXPECT_EQ(back->metaValue<std::string>("source"), "m.png");
        EXPECT_EQ(back->activeVoxelCount(), grid->activeVoxelCount());
        EXPECT_EQ(back->transform(), grid->transform());
        auto b = back->getConstAccessor();
        for (auto it = grid->cbeginValueOn(); it; ++it) {
            const float expected = half ? float(openvdb::math::half(*it)) : *it;
            ASSERT_EQ(b.getValue(it.getCoord()), expected);
        }
    }
}

namespace {

/// A dense reference: the same samples in a plain array, with its own trilinear
/// interpolation and central differences (an implementation independent of OpenVDB's).
struct Dense {
    int nx, ny, nz;
    std::vector<float> v;
    float at(int i, int j, int k) const { return v[(std::size_t(k) * ny + j) * nx + i]; }
    float trilinear(const openvdb::Vec3d& p) const {
        const int i = int(std::floor(p[0])), j = int(std::floor(p[1])), k = int(std::floor(p[2]));
        const double fx = p[0] - i, fy = p[1] - j, fz = p[2] - k;
        double acc = 0;
        for (int c = 0; c < 8; ++c) {
            const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
            const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
            acc += w * at(i + di, j + dj, k + dk);
        }
        return float(acc);
    }
    openvdb::Vec3d cd(int i, int j, int k) const {
        return {0.5 * (at(i + 1, j, k) - at(i - 1, j, k)),
                0.5 * (at(i, j + 1, k) - at(i, j - 1, k)),
                0.5 * (at(i, j, k + 1) - at(i, j, k - 1))};
    }
    bool cellHasAtLeast(const openvdb::Vec3d& p, float t) const {
        const int i = int(std::floor(p[0])), j = int(std::floor(p[1])), k = int(std::floor(p[2]));
        for (int c = 0; c < 8; ++c)
            if (at(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)) >= t)
                return true;
        return false;
    }
};

/// Blobs in noise: the shape of a scan (an object in air whose noise lies below threshold).
Dense makeScanLike(int nx, int ny, int nz) {
    Dense d{nx, ny, nz, std::vector<float>(std::size_t(nx) * ny * nz)};
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> noise(0.f, 0.03f);
    for (int k = 0; k < nz; ++k)
        for (int j = 0; j < ny; ++j)
            for (int i = 0; i < nx; ++i) {
                const double r1 = std::hypot(i - 20.0, j - 24.0, (k - 16.0) * 1.3);
                const double r2 = std::hypot(i - 40.0, j - 14.0, k - 22.0);
                const double v = 0.9 * std::exp(-r1 * r1 / 60.0) + 0.6 * std::exp(-r2 * r2 / 20.0);
                d.v[(std::size_t(k) * ny + j) * nx + i] = float(v) + noise(rng);
            }
    return d;
}

/// A VolumeSource over a dense array (f32 raw semantics), to test the builder alone.
class ArraySource : public io::VolumeSource {
public:
    explicit ArraySource(const Dense& d, io::SampleType type = io::SampleType::Float) : mDense(d) {
        mInfo.nx = d.nx;
        mInfo.ny = d.ny;
        mInfo.nz = d.nz;
        mInfo.type = type;
        mInfo.format = "array";
    }
    const io::VolumeInfo& info() const override { return mInfo; }
    const std::string& path() const override { return mPath; }
    void readSlices(int k0, int count, float* out) override {
        std::copy_n(mDense.v.begin() + std::ptrdiff_t(mInfo.sliceVoxels() * k0),
                    mInfo.sliceVoxels() * count, out);
    }

private:
    const Dense& mDense;
    io::VolumeInfo mInfo;
    std::string mPath = "array";
};

openvdb::Vec3d cdInterpolated(const openvdb::FloatGrid& g, const openvdb::Vec3d& p) {
    auto acc = g.getConstAccessor();
    auto cd = [&](const openvdb::Coord& c) {
        return openvdb::Vec3d(
            0.5 * (acc.getValue(c.offsetBy(1, 0, 0)) - acc.getValue(c.offsetBy(-1, 0, 0))),
            0.5 * (acc.getValue(c.offsetBy(0, 1, 0)) - acc.getValue(c.offsetBy(0, -1, 0))),
            0.5 * (acc.getValue(c.offsetBy(0, 0, 1)) - acc.getValue(c.offsetBy(0, 0, -1))));
    };
    const openvdb::Coord c0 = openvdb::Coord::floor(p);
    const openvdb::Vec3d f = p - c0.asVec3d();
    openvdb::Vec3d acc3(0.0);
    for (int c = 0; c < 8; ++c) {
        const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
        const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
        acc3 += w * cd(c0.offsetBy(di, dj, dk));
    }
    return acc3;
}

openvdb::Vec3d denseCdInterpolated(const Dense& d, const openvdb::Vec3d& p) {
    const int i = int(std::floor(p[0])), j = int(std::floor(p[1])), k = int(std::floor(p[2]));
    const openvdb::Vec3d f(p[0] - i, p[1] - j, p[2] - k);
    openvdb::Vec3d acc(0.0);
    for (int c = 0; c < 8; ++c) {
        const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
        const double w = (di ? f[0] : 1 - f[0]) * (dj ? f[1] : 1 - f[1]) * (dk ? f[2] : 1 - f[2]);
        acc += w * d.cd(i + di, j + dj, k + dk);
    }
    return acc;
}

} // namespace

TEST(GridBuilder, ThresholdHaloKeepsTrilinearAndGradientsExact) {
    const Dense dense = makeScanLike(56, 40, 36);
    ArraySource source(dense);
    volume::BuildOptions opt;
    opt.lower = 0.1f;
    opt.halo = 1; // the documented minimum for trilinear values and CD2 gradients
    volume::BuildReport report;
    auto grid = volume::buildGrid(source, opt, &report);

    const openvdb::Index64 total = openvdb::Index64(dense.nx) * dense.ny * dense.nz;
    EXPECT_LT(report.activeVoxels, total / 2) << "the noise floor must not stay active";

    // GridSampler keeps a reference to its accessor: the accessor must outlive it.
    const openvdb::FloatGrid::ConstAccessor acc = grid->getConstAccessor();
    openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler>
        sampler(acc, grid->transform());
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> ux(2, dense.nx - 3), uy(2, dense.ny - 3),
        uz(2, dense.nz - 3);
    int checked = 0;
    for (int n = 0; n < 200000; ++n) {
        const openvdb::Vec3d p(ux(rng), uy(rng), uz(rng));
        if (!dense.cellHasAtLeast(p, opt.lower))
            continue;
        ++checked;
        ASSERT_FLOAT_EQ(float(sampler.isSample(p)), dense.trilinear(p)) << p;
        const openvdb::Vec3d gs = cdInterpolated(*grid, p), gd = denseCdInterpolated(dense, p);
        ASSERT_NEAR((gs - gd).length(), 0.0, 1e-6) << p;
    }
    EXPECT_GT(checked, 10000);

    // Halo 0 is not enough for gradients: the rule is tight, not merely sufficient.
    opt.halo = 0;
    auto thin = volume::buildGrid(source, opt);
    int gradientDiffers = 0;
    for (int n = 0; n < 200000; ++n) {
        const openvdb::Vec3d p(ux(rng), uy(rng), uz(rng));
        if (!dense.cellHasAtLeast(p, opt.lower))
            continue;
        if ((cdInterpolated(*thin, p) - denseCdInterpolated(dense, p)).length() > 1e-6)
            ++gradientDiffers;
    }
    EXPECT_GT(gradientDiffers, 0);
}

TEST(GridBuilder, IsoRangeKeepsCrossingsAndMarksInsideAboveRange) {
    const Dense dense = makeScanLike(56, 40, 36);
    ArraySource source(dense);
    volume::BuildOptions opt;
    opt.lower = 0.3f;
    opt.upper = 0.5f;
    opt.halo = 1;
    volume::BuildReport report;
    auto grid = volume::buildGrid(source, opt, &report);
    auto acc = grid->getConstAccessor();

    std::mt19937 rng(5);
    std::uniform_real_distribution<double> ux(2, dense.nx - 3), uy(2, dense.ny - 3),
        uz(2, dense.nz - 3);
    openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler>
        sampler(acc, grid->transform());
    int crossing = 0;
    for (int n = 0; n < 200000; ++n) {
        const openvdb::Vec3d p(ux(rng), uy(rng), uz(rng));
        const float v = dense.trilinear(p);
        const float s = float(sampler.isSample(p));
        // Inside a cell where some iso in [A,B] is crossed, the sparse grid is exact...
        const int i = int(p[0]), j = int(p[1]), k = int(p[2]);
        float lo = 1e9f, hi = -1e9f;
        for (int c = 0; c < 8; ++c) {
            const float x = dense.at(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
            lo = std::min(lo, x);
            hi = std::max(hi, x);
        }
        if (lo <= opt.upper && hi >= opt.lower) {
            ++crossing;
            ASSERT_FLOAT_EQ(s, v) << p;
        }
        // ...and everywhere it is on the same side of every iso in [A,B] as the dense volume.
        if (v > opt.upper) {
            ASSERT_GT(s, opt.upper) << p;
        }
        if (v < opt.lower) {
            ASSERT_LT(s, opt.lower) << p;
        }
    }
    EXPECT_GT(crossing, 1000);
    EXPECT_EQ(report.maxValue, *std::max_element(dense.v.begin(), dense.v.end()));
}

/// The kept set by its definition, voxel by voxel: band voxels (whose 3x3x3 neighbourhood,
/// clipped to the volume, holds a value <= upper and one >= lower) dilated by the halo.
std::vector<uint8_t> denseKept(const Dense& m, float lower, float upper, int halo) {
    const std::size_t n = m.v.size();
    std::vector<uint8_t> band(n, 0), kept(n, 0);
    auto index = [&](int i, int j, int k) { return (std::size_t(k) * m.ny + j) * m.nx + i; };
    for (int k = 0; k < m.nz; ++k)
        for (int j = 0; j < m.ny; ++j)
            for (int i = 0; i < m.nx; ++i) {
                float lo = 1e30f, hi = -1e30f;
                for (int c = std::max(0, k - 1); c <= std::min(m.nz - 1, k + 1); ++c)
                    for (int b = std::max(0, j - 1); b <= std::min(m.ny - 1, j + 1); ++b)
                        for (int a = std::max(0, i - 1); a <= std::min(m.nx - 1, i + 1); ++a) {
                            lo = std::min(lo, m.at(a, b, c));
                            hi = std::max(hi, m.at(a, b, c));
                        }
                band[index(i, j, k)] = lo <= upper && hi >= lower;
            }
    for (int k = 0; k < m.nz; ++k)
        for (int j = 0; j < m.ny; ++j)
            for (int i = 0; i < m.nx; ++i) {
                if (!band[index(i, j, k)])
                    continue;
                for (int c = std::max(0, k - halo); c <= std::min(m.nz - 1, k + halo); ++c)
                    for (int b = std::max(0, j - halo); b <= std::min(m.ny - 1, j + halo); ++b)
                        for (int a = std::max(0, i - halo); a <= std::min(m.nx - 1, i + halo); ++a)
                            kept[index(a, b, c)] = 1;
            }
    return kept;
}

TEST(GridBuilder, IntegerSlicesKeepTheDefinedBandAndValues) {
    // 8- and 16-bit scans, held in their own type; one slice holds a sample that is no integer
    // (as luma of RGB is) and is held as floats: every voxel must follow the definition.
    const Dense field = makeScanLike(45, 38, 29);
    for (const auto type : {io::SampleType::UInt8, io::SampleType::UInt16}) {
        const double full = io::typeMaximum(type);
        Dense stored = field;
        for (float& v : stored.v)
            v = float(std::lround(std::clamp(double(v), 0.0, 1.0) * full));
        stored.v[(std::size_t(11) * stored.ny + 7) * stored.nx + 5] += 0.25f;
        ArraySource source(stored, type);
        for (const auto& [lower, upper, halo] :
             {std::tuple{0.1f, std::numeric_limits<float>::infinity(), 2},
              std::tuple{0.25f, 0.45f, 1}}) {
            volume::BuildOptions opt;
            opt.mapping = volume::defaultMapping(type);
            opt.lower = lower;
            opt.upper = upper;
            opt.halo = halo;
            auto grid = volume::buildGrid(source, opt);
            Dense mapped = stored;
            for (float& v : mapped.v)
                v = float(double(v) * opt.mapping.scale + opt.mapping.offset);
            const std::vector<uint8_t> kept = denseKept(mapped, lower, upper, halo);
            const float top = *std::max_element(mapped.v.begin(), mapped.v.end());
            auto acc = grid->getConstAccessor();
            std::size_t on = 0;
            for (int k = 0; k < mapped.nz; ++k)
                for (int j = 0; j < mapped.ny; ++j)
                    for (int i = 0; i < mapped.nx; ++i) {
                        const openvdb::Coord c(i, j, k);
                        const std::size_t p = (std::size_t(k) * mapped.ny + j) * mapped.nx + i;
                        ASSERT_EQ(acc.isValueOn(c), bool(kept[p])) << c;
                        on += kept[p];
                        const float want = kept[p]                   ? mapped.v[p]
                                           : mapped.v[p] > opt.upper ? top
                                                                     : grid->background();
                        ASSERT_EQ(acc.getValue(c), want) << c;
                    }
            EXPECT_GT(on, mapped.v.size() / 20);
            EXPECT_LT(on, mapped.v.size() / 2);
        }
    }
}

TEST(GridBuilder, ConstantRegionsBecomeTiles) {
    Dense d{64, 64, 64, std::vector<float>(64 * 64 * 64, 0.f)};
    for (int k = 8; k < 56; ++k)
        for (int j = 8; j < 56; ++j)
            for (int i = 8; i < 56; ++i)
                d.v[(std::size_t(k) * 64 + j) * 64 + i] = 1.f;
    ArraySource source(d);
    volume::BuildOptions opt;
    opt.lower = 0.5f;
    opt.halo = 1;
    volume::BuildReport report;
    auto grid = volume::buildGrid(source, opt, &report);
    // The block [8,56)^3 is exactly 6^3 leaves of constant 1: each collapses to an active tile.
    // The band and halo reach 2 voxels into the 8^3 - 6^3 leaves around it, which stay leaves.
    EXPECT_EQ(report.activeTiles, 216u);
    EXPECT_EQ(report.leafNodes, 296u);
    auto acc = grid->getConstAccessor();
    EXPECT_EQ(acc.getValue(openvdb::Coord(30, 30, 30)), 1.f);
    EXPECT_TRUE(acc.isValueOn(openvdb::Coord(30, 30, 30)));
    EXPECT_FALSE(acc.isValueOn(openvdb::Coord(2, 2, 2)));
}

TEST(GridBuilder, NegativeDataGetsBackgroundBelowEveryDroppedValue) {
    // Hounsfield-like: air at -1000, tissue at 40. The background must stay below the band,
    // or a renderer would find surfaces in empty space.
    Dense d{32, 32, 32, std::vector<float>(32 * 32 * 32, -1000.f)};
    for (int k = 12; k < 20; ++k)
        for (int j = 12; j < 20; ++j)
            for (int i = 12; i < 20; ++i)
                d.v[(std::size_t(k) * 32 + j) * 32 + i] = 40.f;
    ArraySource source(d);
    volume::BuildOptions opt;
    opt.lower = -500.f;
    auto grid = volume::buildGrid(source, opt);
    EXPECT_EQ(grid->background(), -1000.f);
    EXPECT_EQ(grid->getConstAccessor().getValue(openvdb::Coord(0, 0, 0)), -1000.f);
}

TEST(GridBuilder, RefusesNonFiniteSamplesNamingFileAndSlice) {
    test::ScratchDir dir("nan");
    const fs::path raw = dir / "v.raw";
    test::writeRawF32(raw, 8, 8, 4, [](int i, int j, int k) {
        return (i == 3 && j == 2 && k == 2) ? std::nanf("") : 0.5f;
    });
    io::RawLayout layout;
    layout.nx = layout.ny = 8;
    layout.nz = 4;
    layout.type = io::SampleType::Float;
    io::RawReader reader(raw.string(), layout);
    try {
        volume::buildGrid(reader, volume::BuildOptions{});
        FAIL() << "NaN accepted";
    } catch (const Error& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find(raw.string()), std::string::npos) << what;
        EXPECT_NE(what.find("slice 2"), std::string::npos) << what;
        EXPECT_NE(what.find("NaN"), std::string::npos) << what;
    }
}

TEST(GridBuilder, RefusesBadSpacing) {
    EXPECT_THROW(volume::makeTransform({1, 0, 1}, {0, 0, 0}), Error);
    EXPECT_THROW(volume::makeTransform({1, -2, 1}, {0, 0, 0}), Error);
    EXPECT_THROW(volume::makeTransform({1, 1, std::nan("")}, {0, 0, 0}), Error);
    auto t = volume::makeTransform({2, 2, 2}, {1, 2, 3});
    EXPECT_TRUE(t->hasUniformScale());
    EXPECT_EQ(t->indexToWorld(openvdb::Vec3d(1, 1, 1)), openvdb::Vec3d(3, 4, 5));
}
