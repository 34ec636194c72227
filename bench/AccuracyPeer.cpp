/// @file AccuracyPeer.cpp
/// @brief The peer of `scanvdb_bench accuracy`: OpenVDB's own pipeline (vdb_tool -iso2ls,
/// then vdb_render with the position and normal shaders) on the same camera, scored as our
/// own rows.

#include "Accuracy.h"

#include <OpenImageIO/imagebuf.h>
#include <openvdb/io/File.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <regex>

namespace scanvdb::bench::accuracy {

namespace fs = std::filesystem;

CommandResult runCommand(const std::string& cmd) {
    CommandResult r;
    const double t0 = now();
    FILE* pipe = popen((cmd + " 2>&1").c_str(), "r");
    if (!pipe)
        return r;
    char buf[4096];
    while (std::fgets(buf, sizeof buf, pipe))
        r.output += buf;
    r.rc = pclose(pipe);
    r.seconds = now() - t0;
    return r;
}

namespace {

/// Seconds of the step whose log line contains @a label ("Iso to SDF ... completed in
/// 1 second and 219.647 milliseconds (1219.647ms)" or "... completed in 0.0119 sec").
std::optional<double> parseSeconds(const std::string& log, const std::string& label) {
    std::istringstream is(log);
    std::string line;
    bool armed = false;
    static const std::regex ms(R"(\(([0-9.]+)ms\))"),
        msec(R"(completed in ([0-9.]+) milliseconds)"), sec(R"(completed in ([0-9.]+) sec)");
    while (std::getline(is, line)) {
        if (line.find(label) != std::string::npos)
            armed = true;
        if (!armed || line.find("completed") == std::string::npos)
            continue;
        std::smatch m;
        if (std::regex_search(line, m, ms))
            return std::stod(m[1]) / 1000.0;
        if (std::regex_search(line, m, msec))
            return std::stod(m[1]) / 1000.0;
        if (std::regex_search(line, m, sec))
            return std::stod(m[1]);
    }
    return std::nullopt;
}

bool readExr(const std::string& path, int w, int h, std::vector<float>& rgb) {
    OIIO::ImageBuf buf(path);
    if (!buf.read(0, 0, true, OIIO::TypeDesc::FLOAT))
        return false;
    const auto& spec = buf.spec();
    if (spec.width != w || spec.height != h || spec.nchannels < 3)
        return false;
    rgb.assign(std::size_t(w) * h * 3, 0.f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int ch = 0; ch < 3; ++ch)
                rgb[(std::size_t(y) * w + x) * 3 + ch] = buf.getchannel(x, y, 0, ch);
    return true;
}

std::string vec(const Vec3d& v) {
    std::ostringstream os;
    os << std::setprecision(17) << v.x() << "," << v.y() << "," << v.z();
    return os.str();
}

/// Scores the peer's pictures (the position and normal shaders' EXR values, @a prgb and
/// @a nrgb) pixel by pixel as our own rows; @a wb is the box the position shader spans.
void scorePeer(const Case& c, const std::vector<float>& prgb, const std::vector<float>& nrgb,
               const openvdb::BBoxd& wb, Row& row) {
    const render::Camera& cam = *c.camera;
    const int w = cam.width(), h = cam.height();
    const auto& truth = c.truth[c.analytic ? 0 : 1];
    ErrorStats offRay;
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i) {
            const std::size_t k = std::size_t(j) * w + i;
            const Vec3d n(2.0 * nrgb[3 * k] - 1.0, 2.0 * nrgb[3 * k + 1] - 1.0,
                          2.0 * nrgb[3 * k + 2] - 1.0);
            const bool hit = std::abs(n.length() - 1.0) < 0.05;
            const PixelTruth& pt = truth[k];
            if (!hit) {
                if (pt.hit && !pt.inside)
                    ++row.missed;
                continue;
            }
            const Vec3d p =
                wb.min() + Vec3d(prgb[3 * k], prgb[3 * k + 1], prgb[3 * k + 2]) * wb.extents();
            const render::Ray ray = cam.pixelRay(i, j);
            const double t = (p - ray.eye()).dot(ray.dir());
            offRay.add((p - ray(t)).length() / c.unit);
            // Hits on the box's faces (the rebuilt level set closes a cut-open volume) and
            // within the apron of them are counted apart, as for our own rows.
            if (pt.inside || nearFace(c, p)) {
                ++row.faceHits;
                continue;
            }
            score(c, pt, ray, p, n.unitSafe(), row);
        }
    if (offRay.count() && offRay.p95() > 0.05) {
        row.note =
            "decoded hits lie " + fmt(offRay.p95()) + " vox off their pixel rays (camera mismatch)";
    }
}

} // namespace

Row runPeer(const Case& c, const fs::path& work, std::string* isoNote, double* isoSeconds) {
    Row row;
    row.scene = c.name;
    row.kind = "peer";
    row.march = "vdb_render";
    row.refine = "levelset";
    row.filter = "iso2ls";
    row.gradient = "ls-grad";
    const fs::path in = work / (c.name + ".vdb"), ls = work / (c.name + "_ls.vdb");
    {
        openvdb::FloatGrid::Ptr g =
            openvdb::deepCopyTypedGrid<openvdb::FloatGrid>(c.volume->grid());
        g->setName("density");
        openvdb::io::File(in.string()).write({g});
    }
    const Vec3d vs = c.volume->grid().voxelSize();
    const bool uniform = std::abs(vs.x() - vs.y()) < 1e-9 && std::abs(vs.x() - vs.z()) < 1e-9;
    std::ostringstream isoCmd;
    isoCmd << "vdb_tool -read " << in << " -iso2ls iso=" << c.iso;
    if (!uniform)
        isoCmd << " voxel=" << std::min({vs.x(), vs.y(), vs.z()});
    isoCmd << " -write " << ls;
    const CommandResult iso = runCommand(isoCmd.str());
    if (iso.rc != 0) {
        row.note = "vdb_tool -iso2ls failed";
        return row;
    }
    *isoSeconds = parseSeconds(iso.output, "Iso to SDF").value_or(iso.seconds);
    if (!uniform)
        *isoNote = "anisotropic voxels: resampled to uniform voxel=" +
                   fmt(std::min({vs.x(), vs.y(), vs.z()})) + " by iso2ls";

    const render::Camera& cam = *c.camera;
    const int w = cam.width(), h = cam.height();
    std::ostringstream common;
    common << " -camera ortho -frame " << std::setprecision(17) << cam.frameWidth() << " -res " << w
           << "x" << h << " -translate " << vec(cam.eye()) << " -lookat "
           << vec(cam.eye() + cam.forward()) << " -up " << vec(cam.up()) << " -cpus 1 -v";
    const fs::path pos = work / (c.name + "_pos.exr"), nrm = work / (c.name + "_nrm.exr");
    const CommandResult rp = runCommand("vdb_render " + ls.string() + " " + pos.string() +
                                        " -shader position" + common.str());
    const CommandResult rn = runCommand("vdb_render " + ls.string() + " " + nrm.string() +
                                        " -shader normal" + common.str());
    if (rp.rc != 0 || rn.rc != 0) {
        row.note = "vdb_render failed: " + rp.output.substr(0, 200);
        return row;
    }
    const double trace = std::min(parseSeconds(rp.output, "ray-tracing").value_or(rp.seconds),
                                  parseSeconds(rn.output, "ray-tracing").value_or(rn.seconds));
    std::vector<float> prgb, nrgb;
    if (!readExr(pos.string(), w, h, prgb) || !readExr(nrm.string(), w, h, nrgb)) {
        row.note = "could not read vdb_render's EXR";
        return row;
    }
    // The position shader writes (P - min) / extent over the world box of the level set's
    // active voxels (vdb_render's bbox); decode with the same box.
    openvdb::io::File file(ls.string());
    file.open();
    auto lsGrid = openvdb::gridPtrCast<openvdb::FloatGrid>(file.getGrids()->front());
    file.close();
    const openvdb::BBoxd wb =
        lsGrid->transform().indexToWorld(lsGrid->evalActiveVoxelBoundingBox());
    row.rays = long(w) * h;
    row.usPerRay = trace / double(row.rays) * 1e6;
    scorePeer(c, prgb, nrgb, wb, row);
    return row;
}

} // namespace scanvdb::bench::accuracy
