#pragma once

/// @file Accuracy.h
/// @brief The parts of `scanvdb_bench accuracy` (AccuracyBench.cpp): a scene with its truth,
/// one line of the table, the peer's run (AccuracyPeer.cpp) and the written report
/// (AccuracyReport.cpp).

#include "BenchCommands.h"

#include <scanvdb/analysis/AnalyticScene.h>
#include <scanvdb/analysis/ErrorStats.h>
#include <scanvdb/analysis/Floor.h>
#include <scanvdb/analysis/NormalStudy.h>
#include <scanvdb/render/Camera.h>
#include <scanvdb/render/VolumeScene.h>

#include <array>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace scanvdb::bench::accuracy {

using analysis::ErrorStats;
using openvdb::Vec3d;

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
    const analysis::AnalyticScene* analytic = nullptr; ///< null for the head
    std::unique_ptr<render::VolumeScene> volume;
    float iso = 0.5f;
    double unit = 1.0;
    std::unique_ptr<render::Camera> camera;
    /// Analytic scenes: one truth. Head: one reference render per filter (index by filter).
    std::array<std::vector<PixelTruth>, render::kFilterNames.entries().size()> truth;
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

/// Seconds on a steady clock.
double now();
/// @a v with @a prec significant digits, scientific outside [0.01, 1e4); "-" when not finite.
std::string fmt(double v, int prec = 3);

/// Scores one pixel's hit (world point @a p, normal @a n if any) against the truth.
void score(const Case& c, const PixelTruth& truth, const render::Ray& ray, const Vec3d& p,
           const std::optional<Vec3d>& n, Row& row);
/// True when world point @a w lies within 2 voxels (the widest filter apron) of the faces of
/// the volume's box: there every filter reads the background beyond the data, so neither the
/// truth nor any method is meaningful; such hits are counted apart with the face hits.
bool nearFace(const Case& c, const Vec3d& w);

// The peer: vdb_tool -iso2ls, then vdb_render (AccuracyPeer.cpp).

struct CommandResult {
    int rc = -1;
    std::string output;
    double seconds = 0;
};

/// Runs @a cmd through the shell, stderr into the output.
CommandResult runCommand(const std::string& cmd);

/// The peer on one scene. Fills the row, or sets its note to why it could not run.
Row runPeer(const Case& c, const std::filesystem::path& work, std::string* isoNote,
            double* isoSeconds);

// Writing the results: tables, CSV and prose (AccuracyReport.cpp).

/// The markdown tables that grow scene by scene, and the CSV lines of the floor and normal
/// rows (written after the sorted run rows).
struct ReportTables {
    ReportTables();
    std::ostringstream floors, normals, summary, peerNotes;
    std::vector<std::string> csvExtra;

    /// One filter's reconstruction floor on @a scene, from @a points true surface points.
    void addFloor(const std::string& scene, const analysis::FloorResult& floor, std::size_t points);
    /// One normal operator on @a scene: at the true surface points and at the default's hits.
    void addNormals(const std::string& scene, const std::string& op,
                    const analysis::NormalScore& atSurface, const analysis::NormalScore& atHits);
    /// The summary line of @a scene: the default's row against the best floors (analytic
    /// scenes) and the peer's row, if any, with the goals they meet.
    void addSummary(const Case& c, const Row& def, const std::optional<Row>& peer,
                    double bestFloorD, double bestFloorN, double renderMrays, double isoSeconds);
};

/// Marks each scene's rows on the front of time per ray against mean distance.
void markPareto(std::vector<Row>& rows);
std::string csvLine(const Row& r);

/// Writes accuracy.csv, the plot and the "## Speed against error" section of BENCHMARKS.md in
/// @a out; @a seconds is the time the study took.
void writeReport(const AccuracyBenchOptions& o, const std::filesystem::path& out,
                 const std::vector<Row>& rows, const ReportTables& tables, double seconds);

} // namespace scanvdb::bench::accuracy
