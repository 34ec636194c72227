/// @file AccuracyBench.cpp
/// @brief `scanvdb_bench accuracy`: speed against error on analytic scenes and the MRI head,
/// each filter's reconstruction floor, the normals study and OpenVDB's own pipeline
/// (vdb_tool -iso2ls, vdb_render) on the same camera.
///
/// Everything is measured on one thread so that rates compare per core with vdb_render -cpus 1.
/// Time per ray is the intersection alone (IsoIntersector::intersect over every pixel ray);
/// normals are scored at each hit with the renderer's default operator for that filter, and
/// the operators themselves are compared in the normals study, so the factorial over gradient
/// operators is factored out of the intersection factorial.

#include "BenchCommands.h"

#include "scanvdb/analysis/AnalyticScene.h"
#include "scanvdb/analysis/ErrorStats.h"
#include "scanvdb/analysis/Floor.h"
#include "scanvdb/analysis/NormalStudy.h"
#include "scanvdb/io/SourceFactory.h"
#include "scanvdb/render/Camera.h"
#include "scanvdb/render/Renderer.h"
#include "scanvdb/volume/GridBuilder.h"

#include <OpenImageIO/imagebuf.h>
#include <openvdb/io/File.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <regex>
#include <sstream>
#include <thread>

namespace scanvdb::bench {

namespace {

namespace fs = std::filesystem;
using analysis::AnalyticScene;
using analysis::ErrorStats;
using openvdb::Vec3d;
using render::FilterKind;

constexpr FilterKind kFilters[] = {FilterKind::Linear, FilterKind::CatmullRom, FilterKind::BSpline};

/// What the truth says about one pixel's ray.
struct PixelTruth {
    bool hit = false;
    bool inside = false; ///< the ray enters the volume already inside (a cut-open face)
    double t = 0;
    Vec3d normal{0}; ///< outward unit normal at the true hit (head: of the reference)
};

/// One scene of the study: a grid, its camera and the truth per pixel.
struct Case {
    std::string name, description;
    const AnalyticScene* analytic = nullptr; ///< null for the head
    std::unique_ptr<render::VolumeScene> volume;
    float iso = 0.5f;
    double unit = 1.0;
    std::unique_ptr<render::Camera> camera;
    /// Analytic scenes: one truth. Head: one reference render per filter (index by filter).
    std::array<std::vector<PixelTruth>, 3> truth;
};

/// One line of the table.
struct Row {
    std::string scene, kind = "run", march, refine, filter, gradient, note;
    double step = 0;
    double usPerRay = 0, samplesPerRay = 0;
    ErrorStats dist, normal;
    long hits = 0, missed = 0, falseHits = 0, faceHits = 0, rays = 0, noNormal = 0;
    bool pareto = false, isDefault = false;
    double mrays() const { return usPerRay > 0 ? 1.0 / usPerRay : 0.0; }
};

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

std::string fmt(double v, int prec = 3) {
    if (!std::isfinite(v))
        return "-";
    std::ostringstream os;
    const double a = std::abs(v);
    if (v == 0.0)
        os << "0";
    else if (a >= 0.01 && a < 1e4)
        os << std::setprecision(prec) << v;
    else
        os << std::scientific << std::setprecision(prec - 1) << v;
    return os.str();
}

render::CameraSettings viewFor(const std::string& name, int size) {
    render::CameraSettings cs;
    cs.projection = render::Projection::Orthographic;
    cs.width = cs.height = size;
    cs.azimuthDeg = 30;
    cs.elevationDeg = 20;
    if (name == "marschner-lobb")
        cs.elevationDeg = 35;
    if (name == "head") {
        cs.azimuthDeg = 25;
        cs.elevationDeg = 10;
    }
    return cs;
}

/// Truth of every pixel from the analytic field, over the same box the renderer clips to.
std::vector<PixelTruth> analyticTruth(const Case& c) {
    const auto& f = c.analytic->truth;
    const openvdb::BBoxd box = c.volume->worldBounds();
    std::vector<PixelTruth> out(std::size_t(c.camera->width()) * c.camera->height());
    for (int j = 0; j < c.camera->height(); ++j)
        for (int i = 0; i < c.camera->width(); ++i) {
            render::Ray r = c.camera->pixelRay(i, j);
            if (!r.clip(box))
                continue;
            PixelTruth& pt = out[std::size_t(j) * c.camera->width() + i];
            bool inside = false;
            const auto t = analysis::traceTrueSurface(f, r, r.t0(), r.t1(), 0.05 * c.unit, &inside);
            if (!t)
                continue;
            pt.hit = true;
            pt.inside = inside;
            pt.t = *t;
            pt.normal = -f.gradient(r(*t)).unitSafe();
        }
    return out;
}

/// The head's reference for @a filter: exact refinement onto that filter's surface from a
/// march of 0.02 voxel; normals from the Catmull-Rom analytic gradient at the reference hit.
std::vector<PixelTruth> referenceTruth(const Case& c, FilterKind filter) {
    render::IsoSettings s;
    s.iso = c.iso;
    s.step = 0.02;
    s.refine = render::Refine::Exact;
    s.refineFilter = filter;
    s.march = render::March::HddaRange;
    render::IsoIntersector isect(*c.volume, s);
    render::GradientSettings gs;
    gs.kind = render::GradientKind::Analytic;
    gs.filter = FilterKind::CatmullRom;
    render::GradientSampler grad(*c.volume, gs);
    std::vector<PixelTruth> out(std::size_t(c.camera->width()) * c.camera->height());
    for (int j = 0; j < c.camera->height(); ++j)
        for (int i = 0; i < c.camera->width(); ++i) {
            const auto hit = isect.intersect(c.camera->pixelRay(i, j));
            if (!hit)
                continue;
            PixelTruth& pt = out[std::size_t(j) * c.camera->width() + i];
            pt.hit = true;
            pt.inside = hit->enteredInside;
            pt.t = hit->t;
            if (auto n = grad.normal(hit->index))
                pt.normal = *n;
        }
    return out;
}

/// Scores one pixel's hit (world point @a p, normal @a n if any) against the truth.
void score(const Case& c, const PixelTruth& truth, const render::Ray& ray, const Vec3d& p,
           const std::optional<Vec3d>& n, Row& row) {
    ++row.hits;
    if (!truth.hit)
        ++row.falseHits;
    if (c.analytic) {
        const auto& f = c.analytic->truth;
        const Vec3d g = f.gradient(p);
        row.dist.add(analysis::firstOrderDistance(f.value(p), f.iso, g) / c.unit);
        if (n)
            row.normal.add(analysis::angleDegrees(*n, -g));
        else
            ++row.noNormal;
        return;
    }
    if (!truth.hit || truth.inside)
        return;
    // Depth difference projected on the reference normal: the distance between the two
    // surfaces near this pixel, to first order.
    const double t = (p - ray.eye()).dot(ray.dir());
    row.dist.add(std::abs(t - truth.t) * std::abs(ray.dir().dot(truth.normal)) / c.unit);
    if (n)
        row.normal.add(analysis::angleDegrees(*n, truth.normal));
    else
        ++row.noNormal;
}

/// True when world point @a w lies within 2 voxels (the widest filter apron) of the faces of
/// the volume's box: there every filter reads the background beyond the data, so neither the
/// truth nor any method is meaningful; such hits are counted apart with the face hits.
bool nearFace(const Case& c, const Vec3d& w) {
    const Vec3d i = c.volume->grid().transform().worldToIndex(w);
    const openvdb::CoordBBox b = c.volume->indexBounds();
    for (int a = 0; a < 3; ++a) {
        if (i[a] - (b.min()[a] - 0.5) < 2.0 || (b.max()[a] + 0.5) - i[a] < 2.0)
            return true;
    }
    return false;
}

int filterIndex(FilterKind f) {
    return f == FilterKind::Linear ? 0 : f == FilterKind::CatmullRom ? 1 : 2;
}

/// One intersection setting on one scene: timed pass, then the scoring pass.
Row runSetting(const Case& c, const render::IsoSettings& s, int repeats) {
    Row row;
    row.scene = c.name;
    row.march = render::kMarchNames.name(s.march);
    row.refine = render::kRefineNames.name(s.refine);
    row.filter = render::kFilterNames.name(s.refineFilter);
    row.step = s.march == render::March::Fixed ? 0.0 : s.step;
    render::GradientSettings gs; // the renderer's default operator, interpolated as the CLI does
    gs.filter = s.refineFilter;
    row.gradient = std::string(render::kGradientNames.name(gs.kind)) +
                   (s.refineFilter == FilterKind::Linear ? "-lin" : "-cr");
    render::IsoIntersector isect(*c.volume, s);
    render::GradientSampler grad(*c.volume, gs);
    const int w = c.camera->width(), h = c.camera->height();
    std::vector<render::Ray> rays;
    rays.reserve(std::size_t(w) * h);
    for (int j = 0; j < h; ++j)
        for (int i = 0; i < w; ++i)
            rays.push_back(c.camera->pixelRay(i, j));
    std::vector<std::optional<render::IsoHit>> hits(rays.size());
    double best = 1e300;
    long samples = 0;
    for (int rep = 0; rep < repeats; ++rep) {
        int count = 0;
        const double t0 = now();
        for (std::size_t k = 0; k < rays.size(); ++k)
            hits[k] = isect.intersect(rays[k], &count);
        best = std::min(best, now() - t0);
        samples = count;
    }
    row.rays = long(rays.size());
    row.usPerRay = best / double(rays.size()) * 1e6;
    row.samplesPerRay = double(samples) / double(rays.size());
    const auto& truth = c.truth[c.analytic ? 0 : filterIndex(s.refineFilter)];
    for (std::size_t k = 0; k < rays.size(); ++k) {
        const PixelTruth& pt = truth[k];
        if (!hits[k]) {
            if (pt.hit && !pt.inside)
                ++row.missed;
            continue;
        }
        if (hits[k]->enteredInside || nearFace(c, hits[k]->world)) {
            ++row.faceHits;
            continue;
        }
        score(c, pt, rays[k], hits[k]->world, grad.normal(hits[k]->index), row);
    }
    return row;
}

// ---------------------------------------------------------------------------------------------
// The peer: vdb_tool -iso2ls, then vdb_render with the position and normal shaders.

struct CommandResult {
    int rc = -1;
    std::string output;
    double seconds = 0;
};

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

/// The peer on one scene. Fills @a row, or sets row.note to why it could not run.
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
    return row;
}

// ---------------------------------------------------------------------------------------------
// Output.

void markPareto(std::vector<Row>& rows) {
    std::map<std::string, std::vector<Row*>> byScene;
    for (Row& r : rows)
        if (r.kind == "run")
            byScene[r.scene].push_back(&r);
    for (auto& [name, v] : byScene) {
        std::sort(v.begin(), v.end(), [](const Row* a, const Row* b) {
            return a->usPerRay < b->usPerRay ||
                   (a->usPerRay == b->usPerRay && a->dist.mean() < b->dist.mean());
        });
        double best = 1e300;
        for (Row* r : v) {
            if (r->dist.count() && r->dist.mean() < best) {
                r->pareto = true;
                best = r->dist.mean();
            }
        }
    }
}

std::string csvLine(const Row& r) {
    std::ostringstream os;
    os << std::setprecision(6) << r.scene << "," << r.kind << "," << r.march << "," << r.step << ","
       << r.refine << "," << r.filter << "," << r.gradient << "," << r.usPerRay << "," << r.mrays()
       << "," << r.samplesPerRay << "," << r.dist.mean() << "," << r.dist.p95() << ","
       << r.dist.max() << "," << r.normal.mean() << "," << r.normal.p95() << "," << r.normal.max()
       << "," << r.hits << "," << r.missed << "," << r.falseHits << "," << r.faceHits << ","
       << int(r.pareto) << "," << int(r.isDefault) << ",\"" << r.note << "\"";
    return os.str();
}

std::string tableHeader() {
    return "| march | step | refine | filter | normal op | us/ray | Mrays/s | samples/ray | dist "
           "mean | "
           "p95 | max | normal deg mean | p95 | max | missed | false | faces | |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string tableLine(const Row& r) {
    std::ostringstream os;
    os << "| " << r.march << " | "
       << (r.kind == "peer" ? "-"
           : r.step == 0    ? "256 steps"
                            : fmt(r.step))
       << " | " << r.refine << " | " << r.filter << " | " << r.gradient << " | " << fmt(r.usPerRay)
       << " | " << fmt(r.mrays()) << " | " << (r.kind == "peer" ? "-" : fmt(r.samplesPerRay))
       << " | " << fmt(r.dist.mean()) << " | " << fmt(r.dist.p95()) << " | " << fmt(r.dist.max())
       << " | " << fmt(r.normal.mean()) << " | " << fmt(r.normal.p95()) << " | "
       << fmt(r.normal.max()) << " | " << r.missed << " | " << r.falseHits << " | " << r.faceHits
       << " | " << (r.isDefault ? "**default** " : "") << (r.pareto ? "pareto " : "") << r.note
       << " |\n";
    return os.str();
}

/// Replaces the "## Speed against error" section of @a path (up to the next "## " heading)
/// with @a section, appending it when absent; other sections are left as they are.
void writeSection(const fs::path& path, const std::string& section) {
    std::string text;
    if (fs::exists(path)) {
        std::ifstream in(path);
        std::stringstream ss;
        ss << in.rdbuf();
        text = ss.str();
    } else {
        text = "# Benchmarks\n";
    }
    const std::string head = "## Speed against error";
    const auto start = text.find("\n" + head);
    if (start == std::string::npos) {
        if (!text.empty() && text.back() != '\n')
            text += "\n";
        text += "\n" + section;
    } else {
        auto end = text.find("\n## ", start + 1);
        text = text.substr(0, start + 1) + section +
               (end == std::string::npos ? std::string() : text.substr(end));
    }
    const fs::path tmp = path.string() + ".tmp";
    std::ofstream(tmp) << text;
    fs::rename(tmp, path);
}

std::string machine() {
    std::ifstream cpu("/proc/cpuinfo");
    std::string line, model = "unknown CPU";
    while (std::getline(cpu, line)) {
        if (line.rfind("model name", 0) == 0) {
            model = line.substr(line.find(':') + 2);
            break;
        }
    }
    std::ostringstream os;
    os << model << ", " << std::thread::hardware_concurrency() << " logical CPUs (shared); "
       << "OpenVDB " << OPENVDB_LIBRARY_VERSION_STRING << "; one thread for every timing";
    return os.str();
}

} // namespace

int runAccuracyBench(const AccuracyBenchOptions& o) {
    tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
    const fs::path work = o.workDir, out = o.outDir;
    fs::create_directories(work);
    fs::create_directories(out);
    const bool havePeer =
        o.peer && runCommand("command -v vdb_tool && command -v vdb_render").rc == 0;
    const double start = now();

    std::vector<AnalyticScene> analytic = analysis::standardScenes();
    std::vector<Case> cases;
    for (const AnalyticScene& a : analytic) {
        Case c;
        c.name = a.name;
        c.description = a.description;
        c.analytic = &a;
        c.volume = std::make_unique<render::VolumeScene>(a.grid);
        c.iso = float(a.truth.iso);
        c.unit = a.voxelUnit;
        cases.push_back(std::move(c));
    }
    if (!o.head.empty() && fs::exists(o.head)) {
        io::SourceOptions so;
        so.inputs = {o.head};
        auto src = io::openSource(so);
        volume::BuildOptions bo;
        bo.mapping = volume::defaultMapping(src->info().type);
        Case c;
        c.name = "head";
        c.description = "MRI head brainsmall.den 128x128x84, iso 0.3, against exact renders "
                        "(step 0.02) with the same filter";
        c.volume = std::make_unique<render::VolumeScene>(volume::buildGrid(*src, bo));
        c.iso = 0.3f;
        cases.push_back(std::move(c));
    } else {
        std::cerr << "accuracy: no head at " << o.head << ", skipping it\n";
    }

    std::vector<Row> rows;
    std::ostringstream floorsMd, normalsMd, summaryMd, peerNotes;
    std::vector<std::string> csvExtra;
    normalsMd
        << "| scene | operator | at true surface: mean deg | p95 | max | at default hits: mean deg "
           "| ns/normal | no normal |\n|---|---|---|---|---|---|---|---|\n";
    floorsMd
        << "| scene | filter | floor dist mean (vox) | p95 | max | floor normal deg mean | p95 | "
           "max | lost points |\n|---|---|---|---|---|---|---|---|---|\n";
    summaryMd
        << "| scene | default dist mean (vox) | best floor dist mean | default / best floor | "
           "peer dist mean | default normal deg | best floor normal deg | peer normal deg | "
           "default Mrays/s (render) | peer Mrays/s | peer iso2ls s | goals |\n"
           "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::map<std::string, std::string> fullTables;

    for (Case& c : cases) {
        std::cerr << "accuracy: " << c.name << " ..." << std::endl;
        c.camera =
            std::make_unique<render::Camera>(viewFor(c.name, o.size), c.volume->worldBounds());
        c.volume->bsplineCoefficients();
        c.volume->gradientGrid();
        if (c.analytic)
            c.truth[0] = analyticTruth(c);
        else
            for (FilterKind f : kFilters)
                c.truth[filterIndex(f)] = referenceTruth(c, f);

        // Floors (analytic scenes only).
        std::array<std::optional<analysis::FloorResult>, 3> floors;
        std::vector<Vec3d> pts;
        if (c.analytic) {
            pts = analysis::surfacePoints(c.analytic->truth, c.analytic->interior, o.floorPoints);
            for (FilterKind f : kFilters) {
                floors[filterIndex(f)] = analysis::computeFloor(f, *c.analytic, *c.volume, pts);
                const auto& fr = *floors[filterIndex(f)];
                floorsMd << "| " << c.name << " | " << render::kFilterNames.name(f) << " | "
                         << fmt(fr.distance.mean()) << " | " << fmt(fr.distance.p95()) << " | "
                         << fmt(fr.distance.max()) << " | " << fmt(fr.normalDegrees.mean()) << " | "
                         << fmt(fr.normalDegrees.p95()) << " | " << fmt(fr.normalDegrees.max())
                         << " | " << fr.lost << " of " << pts.size() << " |\n";
                Row fl;
                fl.scene = c.name;
                fl.kind = "floor";
                fl.filter = render::kFilterNames.name(f);
                fl.dist = fr.distance;
                fl.normal = fr.normalDegrees;
                fl.missed = fr.lost;
                csvExtra.push_back(csvLine(fl));
            }
        }

        // The intersection factorial.
        std::vector<Row> sceneRows;
        for (auto m : {render::March::Fixed, render::March::Hdda, render::March::HddaRange}) {
            const std::vector<double> steps =
                m == render::March::Fixed ? std::vector<double>{0.5} : o.steps;
            for (double step : steps)
                for (auto r : {render::Refine::None, render::Refine::Bisect, render::Refine::Secant,
                               render::Refine::Exact})
                    for (FilterKind f : kFilters) {
                        render::IsoSettings s;
                        s.iso = c.iso;
                        s.step = step;
                        s.march = m;
                        s.refine = r;
                        s.refineFilter = f;
                        Row row = runSetting(c, s, o.repeats);
                        const render::IsoSettings def;
                        row.isDefault = m == def.march && step == def.step && r == def.refine &&
                                        f == def.refineFilter;
                        sceneRows.push_back(std::move(row));
                    }
        }
        const Row* def = nullptr;
        for (const Row& r : sceneRows)
            if (r.isDefault)
                def = &r;

        // Full default render (intersection + normals + shading + tile loop), one thread.
        render::RenderSettings rs;
        rs.mode = render::Mode::Normals;
        rs.iso.iso = c.iso;
        rs.gradient.filter = rs.iso.refineFilter;
        double renderMrays = 0;
        for (int rep = 0; rep < std::max(2, o.repeats); ++rep) {
            render::RenderStats st;
            render::renderImage(*c.volume, *c.camera, rs, &st);
            renderMrays = std::max(renderMrays, double(st.rays) / st.traceSeconds * 1e-6);
        }

        // Normals study: every operator at true surface points and at the default's hits.
        if (c.analytic) {
            std::vector<Vec3d> hitPts;
            {
                render::IsoSettings s;
                s.iso = c.iso;
                render::IsoIntersector isect(*c.volume, s);
                for (int j = 0; j < c.camera->height(); ++j)
                    for (int i = 0; i < c.camera->width(); ++i)
                        if (auto hit = isect.intersect(c.camera->pixelRay(i, j)))
                            if (!hit->enteredInside)
                                hitPts.push_back(hit->world);
            }
            for (const auto& op : analysis::standardNormalOperators()) {
                const auto atSurface =
                    analysis::scoreNormals(op, *c.volume, c.analytic->truth, pts);
                const auto atHits =
                    analysis::scoreNormals(op, *c.volume, c.analytic->truth, hitPts);
                normalsMd << "| " << c.name << " | " << op.name << " | "
                          << fmt(atSurface.degrees.mean()) << " | " << fmt(atSurface.degrees.p95())
                          << " | " << fmt(atSurface.degrees.max()) << " | "
                          << fmt(atHits.degrees.mean()) << " | "
                          << fmt(atSurface.secondsPerNormal * 1e9) << " | " << atSurface.none
                          << " |\n";
                Row nr;
                nr.scene = c.name;
                nr.kind = "normal";
                nr.gradient = op.name;
                nr.usPerRay = atSurface.secondsPerNormal * 1e6;
                nr.normal = atSurface.degrees;
                nr.dist = atHits.degrees; // the CSV's dist columns hold the angles at the hits
                nr.note = "dist columns: degrees at default hits";
                csvExtra.push_back(csvLine(nr));
            }
        }

        // The peer.
        std::optional<Row> peer;
        std::string isoNote;
        double isoSeconds = 0;
        if (havePeer) {
            peer = runPeer(c, work, &isoNote, &isoSeconds);
            if (!isoNote.empty())
                peer->note = isoNote + (peer->note.empty() ? "" : "; " + peer->note);
            if (c.name == "marschner-lobb")
                peer->note += std::string(peer->note.empty() ? "" : "; ") +
                              "terraced: the level-set rebuild quantises the open surface";
            peerNotes << "- " << c.name << ": iso2ls " << fmt(isoSeconds) << " s; " << peer->note
                      << "\n";
        }

        // Summary and goals.
        double bestFloorD = 0, bestFloorN = 0;
        if (c.analytic) {
            bestFloorD = 1e300;
            bestFloorN = 1e300;
            for (const auto& f : floors) {
                bestFloorD = std::min(bestFloorD, f->distance.mean());
                bestFloorN = std::min(bestFloorN, f->normalDegrees.mean());
            }
        }
        std::ostringstream goals;
        if (def) {
            if (c.analytic) {
                const double ratio = def->dist.mean() / bestFloorD;
                goals << (ratio <= 1.5 ? "floor x1.5: met"
                                       : "floor x1.5: MISSED (x" + fmt(ratio) + ")");
            }
            if (peer && peer->dist.count()) {
                const bool floorAllows = c.analytic && bestFloorD * 10 < peer->dist.mean();
                const bool tenth = def->dist.mean() <= 0.1 * peer->dist.mean() &&
                                   def->normal.mean() <= 0.1 * peer->normal.mean();
                const bool notWorse = def->dist.mean() <= peer->dist.mean() &&
                                      def->normal.mean() <= peer->normal.mean();
                if (floorAllows)
                    goals << "; 1/10 of peer: " << (tenth ? "met" : "MISSED");
                goals << "; not worse than peer: " << (notWorse ? "met" : "MISSED");
                goals << "; faster: " << (renderMrays > peer->mrays() ? "met" : "MISSED");
            }
            summaryMd << "| " << c.name << " | " << fmt(def->dist.mean()) << " | "
                      << (c.analytic ? fmt(bestFloorD) : "n/a") << " | "
                      << (c.analytic ? fmt(def->dist.mean() / bestFloorD) : "n/a") << " | "
                      << (peer ? fmt(peer->dist.mean()) : "-") << " | " << fmt(def->normal.mean())
                      << " | " << (c.analytic ? fmt(bestFloorN) : "n/a") << " | "
                      << (peer ? fmt(peer->normal.mean()) : "-") << " | " << fmt(renderMrays)
                      << " | " << (peer ? fmt(peer->mrays()) : "-") << " | "
                      << (peer ? fmt(isoSeconds) : "-") << " | " << goals.str() << " |\n";
        }
        if (peer)
            sceneRows.push_back(*peer);
        for (Row& r : sceneRows)
            rows.push_back(std::move(r));
        std::cerr << "accuracy: " << c.name << " done at " << fmt(now() - start) << " s"
                  << std::endl;
    }
    markPareto(rows);

    // CSV.
    {
        std::ofstream csv(out / "accuracy.csv");
        csv << "scene,kind,march,step,refine,filter,gradient,us_per_ray,mrays_s,samples_per_ray,"
               "dist_mean,dist_p95,dist_max,normal_mean,normal_p95,normal_max,hits,missed,"
               "false_hits,face_hits,pareto,default,note\n";
        std::vector<const Row*> sorted;
        for (const Row& r : rows)
            sorted.push_back(&r);
        std::stable_sort(sorted.begin(), sorted.end(), [](const Row* a, const Row* b) {
            return a->scene < b->scene || (a->scene == b->scene && a->usPerRay < b->usPerRay);
        });
        for (const Row* r : sorted)
            csv << csvLine(*r) << "\n";
        for (const std::string& l : csvExtra)
            csv << l << "\n";
    }
    for (const Row& r : rows) {
        auto& t = fullTables[r.scene];
        if (t.empty())
            t = tableHeader();
        t += tableLine(r);
    }

    // Plot.
    std::string plotNote;
    if (!o.plotScript.empty() && runCommand("command -v gnuplot").rc == 0) {
        const auto r =
            runCommand("gnuplot -e \"csv='" + (out / "accuracy.csv").string() + "'; png='" +
                       (out / "accuracy.png").string() + "'\" " + o.plotScript);
        if (r.rc != 0)
            std::cerr << "accuracy: gnuplot failed:\n" << r.output;
    } else {
        plotNote = "(gnuplot not found: no plot written)\n";
    }

    // The written conclusions live beside the driver so a rerun keeps them.
    std::string notes;
    if (!o.notesFile.empty() && fs::exists(o.notesFile)) {
        std::ifstream in(o.notesFile);
        std::stringstream ss;
        ss << in.rdbuf();
        notes = ss.str() + "\n";
    }
    std::ostringstream md;
    md << "## Speed against error\n\n"
       << "Machine: " << machine() << ". Regenerate everything (this section, `docs/accuracy.csv`, "
       << "`docs/accuracy.png`) with:\n\n```\ncmake --build build --target scanvdb_bench\n"
       << "build/scanvdb_bench accuracy --out docs\n```\n\n"
       << "It took " << fmt(now() - start) << " s here. " << o.size << "x" << o.size
       << " orthographic rays per scene. Time per ray is the intersection alone "
       << "(`IsoIntersector::intersect` over every pixel ray, misses included, best of "
       << o.repeats << "); \"render Mrays/s\" is the full default `renderImage` in normals mode "
       << "(intersection, normal, shading, tile loop; best of the passes), comparable to "
          "`vdb_render -cpus 1`'s "
       << "ray-tracing time (position shader; both count every pixel). Hit distance is "
       << "|f(P) - iso| / |grad f(P)| with the TRUE field, in voxels of the smallest edge; normal "
       << "error is the angle to the true normal at the hit, with the renderer's default operator "
       << "(cd2 at grid points, interpolated trilinearly for the linear filter and by Catmull-Rom "
       << "otherwise, as `scanvdb render` does). Missed/false: pixels whose true ray hits and the "
       << "render does not, and the reverse. Faces: hits where the ray enters the volume already "
       << "inside (a cut-open face) or land within 2 voxels (the filter apron) of the box's faces, "
       << "where every filter reads the background beyond the data; they are left out of the "
       << "error figures, for our rows and the peer's alike. The head has no analytic "
       << "truth: each setting is scored against an exact render (step 0.02) with the same filter, "
       << "distance = depth difference times |cos| to the reference normal, normals against the "
       << "Catmull-Rom analytic gradient at the reference hit; so its figures are intersection "
       << "error only, and its peer row is scored against the Catmull-Rom reference.\n\n"
       << notes << "### Default against floor and peer\n\n"
       << summaryMd.str() << "\n"
       << "### Reconstruction floors\n\nPoints on the true surface followed along the true normal "
       << "to the filter's exact iso-surface (no ray marching).\n\n"
       << floorsMd.str() << "\n"
       << "### Normals study\n\nEach operator at " << o.floorPoints << " random points on the true "
       << "surface (pure operator error) and at the default's hits (what the picture shows); cost "
       << "per normal on one thread.\n\n"
       << normalsMd.str() << "\n"
       << "### The peer (vdb_tool -iso2ls, vdb_render)\n\n"
       << peerNotes.str() << "\n"
       << "### Plot\n\n"
       << plotNote
       << "![speed against error](accuracy.png)\n\nEach panel: every setting (x: us per ray, y: "
          "mean "
       << "hit distance, log-log), the Pareto front as a line, the default and the peer marked.\n\n"
       << "### Full tables\n\n";
    for (const auto& [name, table] : fullTables)
        md << "<details><summary>" << name << "</summary>\n\n" << table << "\n</details>\n\n";
    writeSection(out / "BENCHMARKS.md", md.str());
    std::cerr << "accuracy: wrote " << (out / "accuracy.csv") << " and " << (out / "BENCHMARKS.md")
              << " in " << fmt(now() - start) << " s\n";
    return 0;
}

} // namespace scanvdb::bench
