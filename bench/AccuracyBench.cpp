/// @file AccuracyBench.cpp
/// @brief `scanvdb_bench accuracy`: speed against error on analytic scenes and the MRI head,
/// each filter's reconstruction floor, the normals study and OpenVDB's own pipeline
/// (vdb_tool -iso2ls, vdb_render) on the same camera (AccuracyPeer.cpp); AccuracyReport.cpp
/// writes the results.
///
/// Everything is measured on one thread so that rates compare per core with vdb_render -cpus 1.
/// Time per ray is the intersection alone (IsoIntersector::intersect over every pixel ray);
/// normals are scored at each hit with the renderer's default operator for that filter, and
/// the operators themselves are compared in the normals study, so the factorial over gradient
/// operators is factored out of the intersection factorial.

#include "Accuracy.h"

#include <scanvdb/analysis/NormalStudy.h>
#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/render/BSplineCoefficients.h>
#include <scanvdb/render/Renderer.h>
#include <scanvdb/volume/GridBuilder.h>

#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <iostream>

namespace scanvdb::bench {

namespace accuracy {

double now() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

std::string fmt(double v, int prec) {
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

bool nearFace(const Case& c, const Vec3d& w) {
    const Vec3d i = c.volume->grid().transform().worldToIndex(w);
    const openvdb::CoordBBox b = c.volume->indexBounds();
    for (int a = 0; a < 3; ++a) {
        if (i[a] - (b.min()[a] - 0.5) < 2.0 || (b.max()[a] + 0.5) - i[a] < 2.0)
            return true;
    }
    return false;
}

namespace {

namespace fs = std::filesystem;
using render::FilterKind;

constexpr FilterKind kFilters[] = {FilterKind::Linear, FilterKind::CatmullRom, FilterKind::BSpline,
                                   FilterKind::Smooth};
using Floors = std::array<std::optional<analysis::FloorResult>, std::size(kFilters)>;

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

/// Where @a f's entries sit in Case::truth and Floors: its place in kFilters.
int filterIndex(FilterKind f) {
    return int(std::find(std::begin(kFilters), std::end(kFilters), f) - std::begin(kFilters));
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

/// The analytic scenes, then the head when its file exists.
std::vector<Case> makeCases(const std::vector<analysis::AnalyticScene>& analytic,
                            const AccuracyBenchOptions& o) {
    std::vector<Case> cases;
    for (const analysis::AnalyticScene& a : analytic) {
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
    return cases;
}

/// The camera, the volume's lazily built data (so that no timing pays for it) and the truth.
void prepare(Case& c, const AccuracyBenchOptions& o) {
    c.camera = std::make_unique<render::Camera>(viewFor(c.name, o.size), c.volume->worldBounds());
    c.volume->bsplineCoefficients().buildAll();
    c.volume->gradientGrid();
    if (c.analytic)
        c.truth[0] = analyticTruth(c);
    else
        for (FilterKind f : kFilters)
            c.truth[filterIndex(f)] = referenceTruth(c, f);
}

/// Each filter's reconstruction floor at the true surface points @a pts (analytic scenes).
Floors floorsOf(const Case& c, const std::vector<Vec3d>& pts, ReportTables& tables) {
    Floors floors;
    for (FilterKind f : kFilters) {
        floors[filterIndex(f)] = analysis::computeFloor(f, *c.analytic, *c.volume, pts);
        tables.addFloor(c.name, *floors[filterIndex(f)], pts.size());
    }
    return floors;
}

/// The intersection factorial: every march, step, refinement and filter.
std::vector<Row> runFactorial(const Case& c, const AccuracyBenchOptions& o) {
    std::vector<Row> rows;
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
                    rows.push_back(std::move(row));
                }
    }
    return rows;
}

/// Mrays/s of the full default render (intersection + normals + shading + tile loop), one
/// thread, best of the passes.
double defaultRenderMrays(const Case& c, const AccuracyBenchOptions& o) {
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
    return renderMrays;
}

/// Normals study: every operator at the true surface points @a pts and at the default's hits,
/// leaving out the face hits as the render rows do (every filter reads the background there).
void normalsStudy(const Case& c, const std::vector<Vec3d>& pts, ReportTables& tables) {
    std::vector<Vec3d> hitPts;
    {
        render::IsoSettings s;
        s.iso = c.iso;
        render::IsoIntersector isect(*c.volume, s);
        for (int j = 0; j < c.camera->height(); ++j)
            for (int i = 0; i < c.camera->width(); ++i)
                if (auto hit = isect.intersect(c.camera->pixelRay(i, j)))
                    if (!hit->enteredInside && !nearFace(c, hit->world))
                        hitPts.push_back(hit->world);
    }
    for (const auto& op : analysis::standardNormalOperators()) {
        const auto atSurface = analysis::scoreNormals(op, *c.volume, c.analytic->truth, pts);
        const auto atHits = analysis::scoreNormals(op, *c.volume, c.analytic->truth, hitPts);
        tables.addNormals(c.name, op.name, atSurface, atHits);
    }
}

/// The peer's row on @a c, its notes added to @a tables; @a isoSeconds receives the time of
/// its level-set rebuild.
Row peerRow(const Case& c, const fs::path& work, ReportTables& tables, double* isoSeconds) {
    std::string isoNote;
    Row peer = runPeer(c, work, &isoNote, isoSeconds);
    if (!isoNote.empty())
        peer.note = isoNote + (peer.note.empty() ? "" : "; " + peer.note);
    if (c.name == "marschner-lobb")
        peer.note += std::string(peer.note.empty() ? "" : "; ") +
                     "terraced: the level-set rebuild quantises the open surface";
    tables.peerNotes << "- " << c.name << ": iso2ls " << fmt(*isoSeconds) << " s; " << peer.note
                     << "\n";
    return peer;
}

/// Everything measured on one scene; its rows are appended to @a rows.
void runScene(Case& c, const AccuracyBenchOptions& o, const fs::path& work, bool havePeer,
              ReportTables& tables, std::vector<Row>& rows) {
    prepare(c, o);
    Floors floors;
    std::vector<Vec3d> pts;
    if (c.analytic) {
        pts = analysis::surfacePoints(c.analytic->truth, c.analytic->interior, o.floorPoints);
        floors = floorsOf(c, pts, tables);
    }
    std::vector<Row> sceneRows = runFactorial(c, o);
    const Row* def = nullptr;
    for (const Row& r : sceneRows)
        if (r.isDefault)
            def = &r;
    const double renderMrays = defaultRenderMrays(c, o);
    if (c.analytic)
        normalsStudy(c, pts, tables);
    std::optional<Row> peer;
    double isoSeconds = 0;
    if (havePeer)
        peer = peerRow(c, work, tables, &isoSeconds);
    double bestFloorD = 0, bestFloorN = 0;
    if (c.analytic) {
        bestFloorD = 1e300;
        bestFloorN = 1e300;
        for (const auto& f : floors) {
            bestFloorD = std::min(bestFloorD, f->distance.mean());
            bestFloorN = std::min(bestFloorN, f->normalDegrees.mean());
        }
    }
    if (def)
        tables.addSummary(c, *def, peer, bestFloorD, bestFloorN, renderMrays, isoSeconds);
    if (peer)
        sceneRows.push_back(*peer);
    for (Row& r : sceneRows)
        rows.push_back(std::move(r));
}

} // namespace

} // namespace accuracy

int runAccuracyBench(const AccuracyBenchOptions& o) {
    using namespace accuracy;
    tbb::global_control oneThread(tbb::global_control::max_allowed_parallelism, 1);
    const std::filesystem::path work = o.workDir, out = o.outDir;
    std::filesystem::create_directories(work);
    std::filesystem::create_directories(out);
    const bool havePeer =
        o.peer && runCommand("command -v vdb_tool && command -v vdb_render").rc == 0;
    const double start = now();
    const std::vector<analysis::AnalyticScene> analytic = analysis::standardScenes();
    std::vector<Case> cases = makeCases(analytic, o);
    std::vector<Row> rows;
    ReportTables tables;
    for (Case& c : cases) {
        std::cerr << "accuracy: " << c.name << " ..." << std::endl;
        runScene(c, o, work, havePeer, tables, rows);
        std::cerr << "accuracy: " << c.name << " done at " << fmt(now() - start) << " s"
                  << std::endl;
    }
    markPareto(rows);
    writeReport(o, out, rows, tables, now() - start);
    std::cerr << "accuracy: wrote " << (out / "accuracy.csv") << " and " << (out / "BENCHMARKS.md")
              << " in " << fmt(now() - start) << " s\n";
    return 0;
}

} // namespace scanvdb::bench
