/// @file AccuracyReport.cpp
/// @brief What `scanvdb_bench accuracy` writes: accuracy.csv, the plot, and the "## Speed
/// against error" section of BENCHMARKS.md. The section's tables grow scene by scene
/// (ReportTables); its prose is written by the small functions below, one per part.

#include "Accuracy.h"

#include <scanvdb/render/Filter.h>

#include <openvdb/version.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <thread>

namespace scanvdb::bench::accuracy {

namespace fs = std::filesystem;

ReportTables::ReportTables() {
    normals
        << "| scene | operator | at true surface: mean deg | p95 | max | at default hits: mean deg "
           "| ns/normal | no normal |\n|---|---|---|---|---|---|---|---|\n";
    floors
        << "| scene | filter | floor dist mean (vox) | p95 | max | floor normal deg mean | p95 | "
           "max | lost points |\n|---|---|---|---|---|---|---|---|---|\n";
    summary << "| scene | default dist mean (vox) | best floor dist mean | default / best floor | "
               "peer dist mean | default normal deg | best floor normal deg | peer normal deg | "
               "default Mrays/s (render) | peer Mrays/s | peer iso2ls s | goals |\n"
               "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

void ReportTables::addFloor(const std::string& scene, const analysis::FloorResult& fr,
                            std::size_t points) {
    floors << "| " << scene << " | " << render::kFilterNames.name(fr.filter) << " | "
           << fmt(fr.distance.mean()) << " | " << fmt(fr.distance.p95()) << " | "
           << fmt(fr.distance.max()) << " | " << fmt(fr.normalDegrees.mean()) << " | "
           << fmt(fr.normalDegrees.p95()) << " | " << fmt(fr.normalDegrees.max()) << " | "
           << fr.lost << " of " << points << " |\n";
    Row fl;
    fl.scene = scene;
    fl.kind = "floor";
    fl.filter = render::kFilterNames.name(fr.filter);
    fl.dist = fr.distance;
    fl.normal = fr.normalDegrees;
    fl.missed = fr.lost;
    csvExtra.push_back(csvLine(fl));
}

void ReportTables::addNormals(const std::string& scene, const std::string& op,
                              const analysis::NormalScore& atSurface,
                              const analysis::NormalScore& atHits) {
    normals << "| " << scene << " | " << op << " | " << fmt(atSurface.degrees.mean()) << " | "
            << fmt(atSurface.degrees.p95()) << " | " << fmt(atSurface.degrees.max()) << " | "
            << fmt(atHits.degrees.mean()) << " | " << fmt(atSurface.secondsPerNormal * 1e9) << " | "
            << atSurface.none << " |\n";
    Row nr;
    nr.scene = scene;
    nr.kind = "normal";
    nr.gradient = op;
    nr.usPerRay = atSurface.secondsPerNormal * 1e6;
    nr.normal = atSurface.degrees;
    nr.dist = atHits.degrees; // the CSV's dist columns hold the angles at the hits
    nr.note = "dist columns: degrees at default hits";
    csvExtra.push_back(csvLine(nr));
}

namespace {

/// The goals column: the default's distance and normal each within 1.5x of the best filter's
/// floor; against the peer, a tenth of its error (where the floor allows it), not worse, and
/// faster.
std::string goals(const Case& c, const Row& def, const std::optional<Row>& peer, double bestFloorD,
                  double bestFloorN, double renderMrays) {
    std::vector<std::string> parts;
    auto mark = [&](const std::string& what, bool met) {
        parts.push_back(what + ": " + (met ? "met" : "MISSED"));
    };
    if (c.analytic) {
        auto within = [&](const char* what, double ratio) {
            parts.push_back(std::string(what) +
                            " x1.5: " + (ratio <= 1.5 ? "met" : "MISSED (x" + fmt(ratio) + ")"));
        };
        within("floor", def.dist.mean() / bestFloorD);
        within("normal floor", def.normal.mean() / bestFloorN);
    }
    if (peer && peer->dist.count()) {
        const bool floorAllows = c.analytic && bestFloorD * 10 < peer->dist.mean();
        if (floorAllows)
            mark("1/10 of peer", def.dist.mean() <= 0.1 * peer->dist.mean() &&
                                     def.normal.mean() <= 0.1 * peer->normal.mean());
        mark("not worse than peer",
             def.dist.mean() <= peer->dist.mean() && def.normal.mean() <= peer->normal.mean());
        mark("faster", renderMrays > peer->mrays());
    }
    std::string out;
    for (const std::string& p : parts)
        out += (out.empty() ? "" : "; ") + p;
    return out;
}

} // namespace

void ReportTables::addSummary(const Case& c, const Row& def, const std::optional<Row>& peer,
                              double bestFloorD, double bestFloorN, double renderMrays,
                              double isoSeconds) {
    summary << "| " << c.name << " | " << fmt(def.dist.mean()) << " | "
            << (c.analytic ? fmt(bestFloorD) : "n/a") << " | "
            << (c.analytic ? fmt(def.dist.mean() / bestFloorD) : "n/a") << " | "
            << (peer ? fmt(peer->dist.mean()) : "-") << " | " << fmt(def.normal.mean()) << " | "
            << (c.analytic ? fmt(bestFloorN) : "n/a") << " | "
            << (peer ? fmt(peer->normal.mean()) : "-") << " | " << fmt(renderMrays) << " | "
            << (peer ? fmt(peer->mrays()) : "-") << " | " << (peer ? fmt(isoSeconds) : "-") << " | "
            << goals(c, def, peer, bestFloorD, bestFloorN, renderMrays) << " |\n";
}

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

namespace {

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

/// accuracy.csv: the run and peer rows by scene and time per ray, then the floor and normal
/// rows in the order they were made.
void writeCsv(const fs::path& path, const std::vector<Row>& rows,
              const std::vector<std::string>& extra) {
    std::ofstream csv(path);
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
    for (const std::string& l : extra)
        csv << l << "\n";
}

/// Runs gnuplot on the CSV; the note to print where it cannot.
std::string drawPlot(const AccuracyBenchOptions& o, const fs::path& out) {
    if (o.plotScript.empty() || runCommand("command -v gnuplot").rc != 0)
        return "(gnuplot not found: no plot written)\n";
    const auto r = runCommand("gnuplot -e \"csv='" + (out / "accuracy.csv").string() + "'; png='" +
                              (out / "accuracy.png").string() + "'\" " + o.plotScript);
    if (r.rc != 0)
        std::cerr << "accuracy: gnuplot failed:\n" << r.output;
    return "";
}

/// The written conclusions, which live beside the driver so that a rerun keeps them.
std::string readNotes(const AccuracyBenchOptions& o) {
    if (o.notesFile.empty() || !fs::exists(o.notesFile))
        return "";
    std::ifstream in(o.notesFile);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str() + "\n";
}

/// The section's opening: the machine, how to regenerate it, and how each figure is measured.
std::string methodProse(const AccuracyBenchOptions& o, double seconds) {
    std::ostringstream md;
    md << "## Speed against error\n\n"
       << "Machine: " << machine() << ". Regenerate everything (this section, `docs/accuracy.csv`, "
       << "`docs/accuracy.png`) with:\n\n```\ncmake --build build --target scanvdb_bench\n"
       << "build/scanvdb_bench accuracy --out docs\n```\n\n"
       << "It took " << fmt(seconds) << " s here. " << o.size << "x" << o.size
       << " orthographic rays per scene. Time per ray is the intersection alone "
       << "(`IsoIntersector::intersect` over every pixel ray, misses included, best of "
       << o.repeats << "); \"render Mrays/s\" is the full default `renderImage` in normals mode "
       << "(intersection, normal, shading, tile loop; best of the passes), comparable to "
       << "`vdb_render -cpus 1`'s ray-tracing time (position shader; both count every pixel). "
       << "Hit distance is |f(P) - iso| / |grad f(P)| with the TRUE field, in voxels of the "
       << "smallest edge; normal error is the angle to the true normal at the hit, with the "
       << "renderer's default operator (`auto`: the prefiltered B-spline's analytic gradient, or "
       << "cd2 interpolated trilinearly where the grid's noise is a large part of the gradient, "
       << "whatever the filter, as `scanvdb render` does). Missed/false: "
       << "pixels whose true ray hits and the render does not, and the reverse. Faces: hits where "
       << "the ray enters the volume already inside (a cut-open face) or land within 2 voxels "
       << "(the filter apron) of the box's faces, where every filter reads the background beyond "
       << "the data; they are left out of the error figures, for our rows and the peer's alike. "
       << "The head has no analytic truth: each setting is scored against an exact render (step "
       << "0.02) with the same filter, distance = depth difference times |cos| to the reference "
       << "normal, normals against the Catmull-Rom analytic gradient at the reference hit; so its "
       << "figures are intersection error only, and its peer row is scored against the "
       << "Catmull-Rom reference.\n\n";
    return md.str();
}

/// "### TITLE", a blank line, INTRO and BODY, and a blank line.
std::string subsection(const std::string& title, const std::string& intro,
                       const std::string& body) {
    return "### " + title + "\n\n" + intro + body + "\n";
}

/// Each scene's full table, folded.
std::string fullTables(const std::vector<Row>& rows) {
    std::map<std::string, std::string> tables;
    for (const Row& r : rows) {
        auto& t = tables[r.scene];
        if (t.empty())
            t = tableHeader();
        t += tableLine(r);
    }
    std::string md = "### Full tables\n\n";
    for (const auto& [name, table] : tables)
        md += "<details><summary>" + name + "</summary>\n\n" + table + "\n</details>\n\n";
    return md;
}

} // namespace

void writeReport(const AccuracyBenchOptions& o, const fs::path& out, const std::vector<Row>& rows,
                 const ReportTables& tables, double seconds) {
    writeCsv(out / "accuracy.csv", rows, tables.csvExtra);
    const std::string plotNote = drawPlot(o, out);
    const std::string md =
        methodProse(o, seconds) + readNotes(o) +
        subsection("Default against floor and peer", "", tables.summary.str()) +
        subsection("Reconstruction floors",
                   "Points on the true surface followed along the true normal to the filter's "
                   "exact iso-surface (no ray marching).\n\n",
                   tables.floors.str()) +
        subsection("Normals study",
                   "Each operator at " + std::to_string(o.floorPoints) +
                       " random points on the true surface (pure operator error) and at the "
                       "default's hits (what the picture shows); cost per normal on one "
                       "thread.\n\n",
                   tables.normals.str()) +
        subsection("The peer (vdb_tool -iso2ls, vdb_render)", "", tables.peerNotes.str()) +
        subsection("Plot", plotNote,
                   "![speed against error](accuracy.png)\n\nEach panel: every setting (x: us per "
                   "ray, y: mean hit distance, log-log), the Pareto front as a line, the default "
                   "and the peer marked.\n") +
        fullTables(rows);
    writeSection(out / "BENCHMARKS.md", md);
}

} // namespace scanvdb::bench::accuracy
