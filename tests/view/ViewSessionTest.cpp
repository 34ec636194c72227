/// @file ViewSessionTest.cpp
/// @brief The viewer's library side without HTTP: request validation, the camera a pan
/// makes, latest-wins dropping, and frames encoded in memory (read back through OIIO).

#include <scanvdb/core/Error.h>
#include <scanvdb/output/ImageWriter.h>
#include <scanvdb/view/FrameRequest.h>
#include <scanvdb/view/ViewSession.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <cmath>

using namespace scanvdb;

namespace {

/// A ball of radius 6 voxels (value 1 - r / 6 inside, clamped at 0) in a 24^3 box.
openvdb::FloatGrid::Ptr ball() {
    openvdb::initialize();
    auto grid = openvdb::FloatGrid::create(0.f);
    grid->setName("density");
    auto acc = grid->getAccessor();
    for (int i = 0; i < 24; ++i)
        for (int j = 0; j < 24; ++j)
            for (int k = 0; k < 24; ++k) {
                const double r = std::sqrt((i - 11.5) * (i - 11.5) + (j - 11.5) * (j - 11.5) +
                                           (k - 11.5) * (k - 11.5));
                acc.setValue(openvdb::Coord(i, j, k), float(std::max(0.0, 1.0 - r / 6.0)));
            }
    return grid;
}

std::multimap<std::string, std::string>
fields(std::initializer_list<std::pair<const char*, const char*>> l) {
    std::multimap<std::string, std::string> m;
    for (const auto& [k, v] : l)
        m.emplace(k, v);
    return m;
}

std::string refusedField(const std::multimap<std::string, std::string>& f,
                         const render::VolumeScene& scene) {
    try {
        view::parseFrameRequest(f, scene);
    } catch (const ParameterError& e) {
        return e.parameter();
    }
    return "";
}

/// Decodes an in-memory image with OIIO; returns width, height and 8-bit pixels.
std::vector<unsigned char> decode(std::vector<unsigned char> bytes, const char* name,
                                  OIIO::ImageSpec& spec) {
    OIIO::Filesystem::IOMemReader reader(bytes.data(), bytes.size());
    auto in = OIIO::ImageInput::open(name, nullptr, &reader);
    EXPECT_TRUE(in) << OIIO::geterror();
    if (!in)
        return {};
    spec = in->spec();
    std::vector<unsigned char> px(std::size_t(spec.width) * spec.height * spec.nchannels);
    EXPECT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::UINT8, px.data()));
    return px;
}

} // namespace

TEST(FrameRequest, EveryFieldIsChecked) {
    const render::VolumeScene scene(ball());
    const view::FrameRequest d = view::parseFrameRequest({}, scene);
    EXPECT_EQ(d.mode, render::Mode::Phong);
    EXPECT_DOUBLE_EQ(d.iso, 0.5);
    EXPECT_FALSE(d.seq);
    const auto r = view::parseFrameRequest(fields({{"mode", "slice"},
                                                   {"iso", "0.25"},
                                                   {"w", "64"},
                                                   {"h", "32"},
                                                   {"axis", "x"},
                                                   {"slice", "23"},
                                                   {"client", "ab1"},
                                                   {"seq", "7"},
                                                   {"format", "jpeg"}}),
                                           scene);
    EXPECT_EQ(r.mode, render::Mode::Slice);
    EXPECT_EQ(r.width, 64);
    EXPECT_EQ(r.axis, 0);
    EXPECT_EQ(*r.slice, 23);
    EXPECT_EQ(*r.seq, 7u);

    EXPECT_EQ(refusedField(fields({{"iso", "nan"}}), scene), "iso");
    EXPECT_EQ(refusedField(fields({{"iso", "1.5"}}), scene), "iso"); // above the value range
    EXPECT_EQ(refusedField(fields({{"w", "4097"}}), scene), "w");
    EXPECT_EQ(refusedField(fields({{"h", "-1"}}), scene), "h");
    EXPECT_EQ(refusedField(fields({{"mode", "volume"}}), scene), "mode");
    EXPECT_EQ(refusedField(fields({{"az", "1e400"}}), scene), "az");
    EXPECT_EQ(refusedField(fields({{"el", "89.5"}}), scene), "el");
    EXPECT_EQ(refusedField(fields({{"slice", "24"}}), scene), "slice");
    EXPECT_EQ(refusedField(fields({{"file", "x.vdb"}}), scene), "file");
    EXPECT_EQ(refusedField(fields({{"zoom", "2"}, {"zoom", "3"}}), scene), "zoom");
    EXPECT_EQ(refusedField(fields({{"seq", "1"}}), scene), "seq"); // needs a client
    EXPECT_EQ(refusedField(fields({{"client", "a/b"}, {"seq", "1"}}), scene), "client");
    EXPECT_EQ(refusedField(fields({{"lod", "2"}}), scene), "lod");
    EXPECT_EQ(refusedField(fields({{"lod", "-1"}}), scene), "lod");
}

TEST(ViewSession, MovingFramesComeFromTheCoarseCopy) {
    view::ViewSession session(ball());
    const render::VolumeScene &fine = session.scene(), &coarse = session.previewScene();
    EXPECT_DOUBLE_EQ(coarse.grid().voxelSize().x(), 2 * fine.grid().voxelSize().x());
    EXPECT_LT(coarse.grid().activeVoxelCount(), fine.grid().activeVoxelCount() / 4);
    auto frame = [&](const char* mode, const char* lod) {
        return session.renderFrame(view::parseFrameRequest(
            fields({{"mode", mode}, {"iso", "0.3"}, {"w", "64"}, {"h", "64"}, {"lod", lod}}),
            fine));
    };
    // Same camera (the volume's), same ball: the hit pixels, a disc of radius 4.2 voxels in
    // a frame fitted to the 24-voxel box, agree within a coarse voxel's rim; the pixels do not.
    const view::FrameResult f0 = frame("phong", "0"), f1 = frame("phong", "1");
    ASSERT_GT(f0.stats.hits, 200u);
    EXPECT_NEAR(double(f1.stats.hits), double(f0.stats.hits), 0.15 * double(f0.stats.hits));
    EXPECT_NE(f0.bytes, f1.bytes);
    // Slices show the volume's own voxels whatever the level.
    EXPECT_EQ(frame("slice", "0").bytes, frame("slice", "1").bytes);
}

TEST(FrameRequest, PanMovesEyeAndTargetAcrossTheView) {
    const render::VolumeScene scene(ball());
    const openvdb::BBoxd box = scene.worldBounds();
    const double radius = 0.5 * (box.max() - box.min()).length();
    for (const char* proj : {"ortho", "persp"}) {
        auto f = fields({{"proj", proj}, {"az", "30"}, {"el", "20"}, {"zoom", "1.5"}});
        const render::Camera centred(
            view::frameSetup(view::parseFrameRequest(f, scene), scene).camera, box);
        f.emplace("panx", "0.25");
        f.emplace("pany", "-0.5");
        const view::FrameSetup s = view::frameSetup(view::parseFrameRequest(f, scene), scene);
        const render::Camera panned(s.camera, box);
        const render::Vec3d shift =
            centred.right() * (0.25 * radius) - centred.up() * (0.5 * radius);
        EXPECT_NEAR((panned.eye() - centred.eye() - shift).length(), 0.0, 1e-9) << proj;
        EXPECT_NEAR((panned.forward() - centred.forward()).length(), 0.0, 1e-12) << proj;
        EXPECT_NEAR((panned.up() - centred.up()).length(), 0.0, 1e-12) << proj;
        EXPECT_NEAR(panned.frameWidth(), centred.frameWidth(), 1e-9) << proj;
        // The box centre lands where the pan says: left of and above the image centre.
        double x, y;
        ASSERT_TRUE(panned.worldToRaster(box.getCenter(), x, y));
        EXPECT_LT(x, 256.0);
        EXPECT_LT(y, 256.0);
    }
}

TEST(ViewSession, FramesAreTheRenderersPixels) {
    view::ViewSession session(ball());
    auto request = view::parseFrameRequest(
        fields({{"mode", "normals"}, {"iso", "0.3"}, {"w", "40"}, {"h", "30"}, {"az", "20"}}),
        session.scene());
    const view::FrameResult f = session.renderFrame(request);
    EXPECT_EQ(f.mimeType, "image/png");
    EXPECT_EQ(f.width, 40);
    EXPECT_EQ(f.stats.rays, 40u * 30u);
    EXPECT_GT(f.stats.hits, 0u);

    // The same film through the batch path, encoded by hand: every byte of every pixel.
    const view::FrameSetup setup = view::frameSetup(request, session.scene());
    const render::Camera camera(setup.camera, session.scene().worldBounds());
    const render::Film film = render::renderImage(session.scene(), camera, setup.settings);
    OIIO::ImageSpec spec;
    const std::vector<unsigned char> px = decode(f.bytes, "frame.png", spec);
    ASSERT_EQ(spec.width, 40);
    ASSERT_EQ(spec.nchannels, 4);
    for (int y = 0; y < 30; ++y)
        for (int x = 0; x < 40; ++x) {
            if (!film.hit(x, y))
                continue; // opaque pixels (OIIO premultiplies on read)
            for (int c = 0; c < 3; ++c) {
                const float v = render::linearToSrgb(film.rgba(x, y)[c]);
                ASSERT_EQ(px[(y * 40 + x) * 4 + c], std::lround(std::clamp(v, 0.f, 1.f) * 255.f))
                    << x << "," << y;
            }
        }

    request.format = view::FrameRequest::Format::Jpeg;
    const view::FrameResult j = session.renderFrame(request);
    EXPECT_EQ(j.mimeType, "image/jpeg");
    ASSERT_GE(j.bytes.size(), 2u);
    EXPECT_EQ(j.bytes[0], 0xFF);
    EXPECT_EQ(j.bytes[1], 0xD8);
    decode(j.bytes, "frame.jpg", spec);
    EXPECT_EQ(spec.nchannels, 3);
}

TEST(ViewSession, LatestWins) {
    view::ViewSession session(ball());
    auto r = view::parseFrameRequest(
        fields({{"w", "8"}, {"h", "8"}, {"client", "a"}, {"seq", "5"}}), session.scene());
    EXPECT_NO_THROW(session.renderFrame(r));
    r.seq = 3; // older than one already seen from client a
    EXPECT_THROW(session.renderFrame(r), view::FrameDropped);
    r.client = "b"; // another client's order is its own
    EXPECT_NO_THROW(session.renderFrame(r));
    r.client = "a";
    r.seq = 6;
    EXPECT_NO_THROW(session.renderFrame(r));
    r.seq.reset(); // without a sequence number a frame always renders
    EXPECT_NO_THROW(session.renderFrame(r));
}
