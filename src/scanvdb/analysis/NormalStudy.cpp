/// @file NormalStudy.cpp
/// @brief Angular error and cost of the normal operators.

#include "scanvdb/analysis/NormalStudy.h"

#include <chrono>
#include <optional>

namespace scanvdb::analysis {

using render::FilterKind;
using render::GradientKind;

std::vector<NormalOperator> standardNormalOperators() {
    std::vector<NormalOperator> ops;
    auto add = [&](std::string name, GradientKind kind, FilterKind filter, bool q8 = false) {
        NormalOperator op;
        op.name = std::move(name);
        op.settings.kind = kind;
        op.settings.filter = filter;
        op.settings.quantize8 = q8;
        ops.push_back(op);
    };
    add("auto", GradientKind::Auto, FilterKind::BSpline);
    add("cd2-lin", GradientKind::CD2, FilterKind::Linear);
    add("cd2-cr", GradientKind::CD2, FilterKind::CatmullRom);
    add("cd4-cr", GradientKind::CD4, FilterKind::CatmullRom);
    add("cd6-cr", GradientKind::CD6, FilterKind::CatmullRom);
    add("analytic-lin", GradientKind::Analytic, FilterKind::Linear);
    add("analytic-cr", GradientKind::Analytic, FilterKind::CatmullRom);
    add("analytic-bs", GradientKind::Analytic, FilterKind::BSpline);
    add("analytic-smooth", GradientKind::Analytic, FilterKind::Smooth);
    add("grid-lin", GradientKind::Precomputed, FilterKind::Linear);
    add("handfd-lin", GradientKind::HandFD, FilterKind::Linear);
    add("handfd8-lin", GradientKind::HandFD, FilterKind::Linear, true);
    return ops;
}

NormalScore scoreNormals(const NormalOperator& op, const render::VolumeScene& volume,
                         const AnalyticField& truth,
                         const std::vector<openvdb::Vec3d>& worldPoints) {
    NormalScore score;
    render::GradientSampler sampler(volume, op.settings);
    const auto& xform = volume.grid().transform();
    std::vector<openvdb::Vec3d> index;
    index.reserve(worldPoints.size());
    for (const auto& w : worldPoints)
        index.push_back(xform.worldToIndex(w));
    std::vector<std::optional<openvdb::Vec3d>> normals(index.size());
    for (std::size_t i = 0; i < index.size(); ++i)
        normals[i] = sampler.normal(index[i]);
    const auto start = std::chrono::steady_clock::now();
    for (std::size_t i = 0; i < index.size(); ++i)
        normals[i] = sampler.normal(index[i]);
    const double secs =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    score.secondsPerNormal = index.empty() ? 0.0 : secs / double(index.size());
    for (std::size_t i = 0; i < index.size(); ++i) {
        if (!normals[i]) {
            ++score.none;
            continue;
        }
        score.degrees.add(angleDegrees(*normals[i], -truth.gradient(worldPoints[i])));
    }
    return score;
}

} // namespace scanvdb::analysis
