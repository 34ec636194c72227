/// @file ConvertCommand.cpp
/// @brief `scanvdb convert`: a scan (mosaic, stack, raw, .den) to a sparse .vdb.

#include "Commands.h"
#include "OptionParsing.h"
#include "Progress.h"
#include "ScanInput.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>
#include <scanvdb/core/Version.h>
#include <scanvdb/io/DicomReader.h>
#include <scanvdb/io/LabelTable.h>
#include <scanvdb/io/SourceFactory.h>
#include <scanvdb/io/StackReader.h>
#include <scanvdb/output/MeshWriter.h>
#include <scanvdb/store/NanoVdbWriter.h>
#include <scanvdb/store/VdbFile.h>
#include <scanvdb/volume/ColorGrid.h>
#include <scanvdb/volume/GridBuilder.h>
#include <scanvdb/volume/GridMetadata.h>
#include <scanvdb/volume/IsoMesh.h>
#include <scanvdb/volume/LabelGrids.h>
#include <scanvdb/volume/LevelSetBuilder.h>
#include <scanvdb/volume/NormalGrid.h>
#include <scanvdb/volume/Slab.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace scanvdb::cli {

namespace {

struct ConvertOptions : ScanInputOptions {
    std::string output;
    store::Compression compression = store::Compression::Blosc;
    bool half = false;
    bool force = false;
    std::optional<double> levelSetIso, meshIso;
    double adaptivity = 0.0;
    std::string mesh, nanovdb;
    bool normals = false;
    volume::UpAxis up = volume::UpAxis::Z;
    bool labelsGiven = false;
    std::string labels; ///< lookup table of label names; empty: label_N
    std::string slab;   ///< K/N: slab K (from 0) of N, for `scanvdb merge`
    bool rgb = false;   ///< add the Vec3 grid 'color'
};

/// --slab K/N.
volume::SlabSpec slabSpec(const std::string& text) {
    const std::size_t slash = text.find('/');
    auto number = [&](const std::string& part) {
        if (part.empty() || part.find_first_not_of("0123456789") != std::string::npos ||
            part.size() > 9)
            throw Error("--slab", "'" + text + "' is not K/N (slab K of N, K from 0)");
        return std::stoi(part);
    };
    if (slash == std::string::npos)
        number("");
    return {number(text.substr(0, slash)), number(text.substr(slash + 1))};
}

std::string mebibytes(std::size_t bytes) {
    char buf[32];
    std::snprintf(buf, sizeof(buf), "%.2f MiB", double(bytes) / (1024.0 * 1024.0));
    return buf;
}

/// The outputs of one conversion, claimed before any work (core::OutputSet): they appear
/// together at the end, or not at all.
struct ConvertOutputs {
    core::PendingOutput* vdb = nullptr;
    core::PendingOutput* mesh = nullptr;
    core::PendingOutput* nanovdb = nullptr;
};

/// Refuses, before any work, options that conflict and outputs that could not be written, and
/// claims the outputs in @a set.
ConvertOutputs checkPlan(const ConvertOptions& o, const volume::BuildOptions& build,
                         core::OutputSet& set) {
    store::requireCompression(o.compression);
    const std::optional<double> meshIso = o.meshIso ? o.meshIso : o.levelSetIso;
    if (!o.mesh.empty() && !meshIso)
        throw Error("--mesh", "needs an iso-value: give --mesh-iso or --levelset");
    if (o.meshIso && o.mesh.empty())
        throw Error("--mesh-iso", "only applies with --mesh");
    if (!o.mesh.empty())
        output::meshFormatFromPath(o.mesh);
    if (o.levelSetIso)
        volume::checkIsoInBand(*o.levelSetIso, build, "levelSetIso");
    if (meshIso && !o.mesh.empty())
        volume::checkIsoInBand(*meshIso, build, "meshIso");
    if (std::filesystem::path(o.output).extension() != ".vdb")
        throw Error(o.output, "the output must be a .vdb file");
    if (!o.nanovdb.empty() && std::filesystem::path(o.nanovdb).extension() != ".nvdb")
        throw Error(o.nanovdb, "a NanoVDB output must be a .nvdb file (--nanovdb)");
    ConvertOutputs out;
    out.vdb = &set.add(o.output);
    if (!o.mesh.empty())
        out.mesh = &set.add(o.mesh);
    if (!o.nanovdb.empty())
        out.nanovdb = &set.add(o.nanovdb);
    return out;
}

/// The level set 'surface' of --levelset, added to @a grids; returns its summary line.
std::string addLevelSet(const ConvertOptions& o, const openvdb::FloatGrid& density,
                        openvdb::GridPtrVec& grids,
                        std::vector<openvdb::FloatGrid::ConstPtr>& nano) {
    volume::LevelSetOptions ls;
    ls.iso = float(*o.levelSetIso);
    openvdb::FloatGrid::Ptr surface = volume::buildLevelSet(density, ls);
    surface->setSaveFloatAsHalf(o.half);
    volume::stampProvenance(*surface, o.up);
    grids.push_back(surface);
    nano.push_back(surface);
    char buf[160];
    std::snprintf(buf, sizeof(buf),
                  "grid 'surface': level set of iso %g, %llu active voxels, voxel %g, half width "
                  "%g voxels\n",
                  ls.iso, (unsigned long long)surface->activeVoxelCount(), surface->voxelSize()[0],
                  ls.halfWidth);
    return buf;
}

/// The Vec3 grid 'color' of --rgb (half float), added to @a grids; returns its summary line.
/// Every file this conversion reads, so that no output replaces one of them.
void protectInputs(const ConvertOptions& o, core::OutputSet& outputs) {
    for (const std::string& input : o.inputs)
        outputs.protectInput(input);
    if (!o.labels.empty())
        outputs.protectInput(o.labels);
}

std::string addColor(const ConvertOptions& o, const io::SourceOptions& srcOpt, io::SampleType type,
                     const volume::BuildOptions& build, const openvdb::FloatGrid& density,
                     openvdb::GridPtrVec& grids) {
    openvdb::Vec3SGrid::Ptr color = volume::buildScanColorGrid(density, srcOpt, build.mapping);
    color->setSaveFloatAsHalf(true);
    volume::stampProvenance(*color, o.up);
    grids.push_back(color);
    char buf[120];
    std::snprintf(buf, sizeof(buf), "grid 'color': RGB%s, %llu active voxels (half float)\n",
                  volume::mapsToSrgb(type, build.mapping) ? " (linear, from sRGB)" : "",
                  (unsigned long long)color->activeVoxelCount());
    return buf;
}

/// The Vec3 grid 'normal' of --normals, added to @a grids; returns its summary line.
std::string addNormals(const ConvertOptions& o, const openvdb::FloatGrid& density,
                       openvdb::GridPtrVec& grids) {
    openvdb::Vec3SGrid::Ptr normals = volume::buildNormalGrid(density);
    normals->setSaveFloatAsHalf(o.half);
    grids.push_back(normals);
    char buf[120];
    std::snprintf(buf, sizeof(buf), "grid 'normal': outward unit normals, %llu active voxels\n",
                  (unsigned long long)normals->activeVoxelCount());
    return buf;
}

/// The mesh of --mesh; returns its summary line.
std::string writeMeshOutput(const ConvertOptions& o, const openvdb::FloatGrid& density,
                            const std::string& sourcePath, core::PendingOutput& target) {
    const double iso = o.meshIso ? *o.meshIso : *o.levelSetIso;
    const volume::IsoMesh mesh = volume::extractIsoMesh(density, float(iso), o.adaptivity);
    output::MeshWriteOptions mo;
    // OBJ is Y-up: a Z-up world goes in as (x, z, -y), a Y-up world (--up y) as it is.
    mo.zUpToYUp =
        output::meshFormatFromPath(o.mesh) == output::MeshFormat::Obj && o.up == volume::UpAxis::Z;
    mo.comment =
        std::string("scanvdb ") + kVersion + " iso " + std::to_string(iso) + " of " + sourcePath;
    output::writeMesh(target, mesh, mo);
    char buf[160];
    std::snprintf(buf, sizeof(buf), "mesh: %zu vertices, %zu faces at iso %g -> %s\n",
                  mesh.points.size(), mesh.faceCount(), iso, o.mesh.c_str());
    return buf;
}

void printSummary(const ConvertOptions& o, const io::VolumeSource& source,
                  const volume::BuildOptions& build, const volume::BuildReport& report) {
    const io::VolumeInfo& info = source.info();
    const double total = double(info.sliceVoxels()) * info.nz;
    std::printf("%s: %s %dx%dx%d %s (%s) -> %s\n", source.path().c_str(), info.format.c_str(),
                info.nx, info.ny, info.nz, io::kSampleTypeNames.name(info.type),
                info.description.c_str(), o.output.c_str());
    std::printf("grid '%s': %llu active voxels (%.1f%% of %.0f), %llu leaves, %llu active tiles, "
                "values [%g, %g], background %g\n",
                build.gridName.c_str(), (unsigned long long)report.activeVoxels,
                100.0 * double(report.activeVoxels) / total, total,
                (unsigned long long)report.leafNodes, (unsigned long long)report.activeTiles,
                report.minValue, report.maxValue, report.background);
    std::printf("memory %s = %.1f%% of dense (%s); converted in %.3f s\n",
                mebibytes(report.memoryBytes).c_str(),
                100.0 * double(report.memoryBytes) / double(report.denseBytes),
                mebibytes(report.denseBytes).c_str(), report.seconds);
}

/// --labels: one fog grid per label of a segmentation instead of one density grid.
void runLabels(const ConvertOptions& o, const io::SourceOptions& srcOpt, io::VolumeSource& source,
               const volume::BuildOptions& build) {
    if (o.levelSetIso || !o.mesh.empty() || o.normals || !o.nanovdb.empty() ||
        o.up != volume::UpAxis::Z)
        throw Error("--labels", "makes one grid per label; it excludes --levelset, --mesh, "
                                "--normals, --nanovdb and --up");
    const std::map<int, std::string> names =
        o.labels.empty() ? std::map<int, std::string>{} : io::readLabelTable(o.labels);
    if (std::filesystem::path(o.output).extension() != ".vdb")
        throw Error(o.output, "the output must be a .vdb file");
    store::requireCompression(o.compression);
    core::OutputSet outputs(o.force);
    protectInputs(o, outputs);
    core::PendingOutput& vdbOut = outputs.add(o.output);
    const std::vector<int> labels = volume::findLabels(source);
    if (labels.empty())
        throw Error(source.path(), "holds no label other than 0");
    const auto grids =
        volume::buildLabelGrids([&srcOpt] { return io::openSource(srcOpt); }, labels, names, build);
    openvdb::GridPtrVec out;
    for (const auto& g : grids) {
        g.grid->setSaveFloatAsHalf(o.half);
        volume::stampProvenance(*g.grid, o.up);
        g.grid->insertMeta("source", openvdb::StringMetadata(source.path()));
        g.grid->insertMeta("label_voxels", openvdb::Int64Metadata(openvdb::Int64(g.labelVoxels)));
        if (build.indexToWorld)
            g.grid->insertMeta("world_frame", openvdb::StringMetadata(
                                                  io::kWorldFrameNames.name(build.worldFrame)));
        out.push_back(g.grid);
    }
    openvdb::MetaMap fileMeta;
    fileMeta.insertMeta("creator", openvdb::StringMetadata(std::string("scanvdb ") + kVersion));
    store::writeVdb(vdbOut, out, fileMeta, o.compression);
    outputs.commit();
    std::printf("%s: %zu label(s) -> %s\n", source.path().c_str(), grids.size(), o.output.c_str());
    for (const auto& g : grids)
        std::printf("grid '%s': label %d, %llu voxels, %llu active\n", g.grid->getName().c_str(),
                    g.label, (unsigned long long)g.labelVoxels,
                    (unsigned long long)g.grid->activeVoxelCount());
}

void runConvert(const ConvertOptions& o) {
    const io::SourceOptions srcOpt = sourceOptions(o);
    auto source = io::openSource(srcOpt);
    if (o.inputs.size() > 1 && !srcOpt.raw && !srcOpt.isMosaic() &&
        io::listStackFiles(o.inputs) != o.inputs)
        std::cerr << "scanvdb: note: slice files are read in name order (natural: s2 before "
                     "s10), not in the order given\n";
    if (auto* dicom = dynamic_cast<io::DicomReader*>(source.get())) {
        for (const std::string& note : dicom->notes())
            std::printf("%s\n", note.c_str());
    } else if (!o.series.empty() || o.allowGaps) {
        throw Error(!o.series.empty() ? "--series" : "--allow-gaps",
                    "only applies to a DICOM series");
    }
    volume::BuildOptions build = buildOptions(o, source->info());
    std::optional<volume::SlabSpec> slab;
    if (!o.slab.empty()) {
        if (o.labelsGiven || o.levelSetIso || !o.mesh.empty() || o.normals || !o.nanovdb.empty())
            throw Error("--slab", "converts a part of the density grid; --labels, --levelset, "
                                  "--mesh, --normals and --nanovdb need the whole (convert it "
                                  "whole, or derive them from the merged grid)");
        slab = slabSpec(o.slab);
        build.slices = volume::slabSlices(*slab, source->info().nz);
    }
    if (o.rgb && (o.labelsGiven || slab))
        throw Error("--rgb", "adds the colour of a whole colour scan; it excludes --labels and "
                             "--slab");
    if (o.rgb && source->info().format != "stack" && source->info().format != "mosaic")
        throw Error(source->path(), "is a " + source->info().format +
                                        " volume, which holds no colour (--rgb needs a slice "
                                        "stack or mosaic of RGB images)");
    if (o.labelsGiven)
        return runLabels(o, srcOpt, *source, build);
    core::OutputSet outputs(o.force);
    protectInputs(o, outputs);
    const ConvertOutputs out = checkPlan(o, build, outputs);

    ProgressBar bar("converting");
    build.progress = [&bar](int done, int total) { bar.update(done, total); };
    volume::BuildReport report;
    openvdb::FloatGrid::Ptr grid = volume::buildGrid(*source, build, &report);
    // A slab is saved in full float (its unfinished values must survive); the merge applies
    // --half to the whole.
    grid->setSaveFloatAsHalf(o.half && !slab);
    volume::stampBuildMetadata(*grid, *source, build, o.up);
    if (slab)
        volume::stampSlabMetadata(
            *grid, *slab, *build.slices,
            openvdb::Vec3i(source->info().nx, source->info().ny, source->info().nz), report,
            o.half);
    volume::applyUpAxis(*grid, o.up);

    openvdb::GridPtrVec grids{grid};
    std::vector<openvdb::FloatGrid::ConstPtr> nanoGrids{grid};
    std::string extra;
    if (o.rgb)
        extra += addColor(o, srcOpt, source->info().type, build, *grid, grids);
    if (o.levelSetIso)
        extra += addLevelSet(o, *grid, grids, nanoGrids);
    if (o.normals)
        extra += addNormals(o, *grid, grids);
    if (out.mesh)
        extra += writeMeshOutput(o, *grid, source->path(), *out.mesh);
    if (out.nanovdb) {
        store::writeNanoVdb(*out.nanovdb, nanoGrids);
        extra += "nanovdb: " + std::to_string(nanoGrids.size()) + " float grid(s) -> " + o.nanovdb +
                 "\n";
    }

    openvdb::MetaMap fileMeta;
    fileMeta.insertMeta("creator", openvdb::StringMetadata(std::string("scanvdb ") + kVersion));
    store::writeVdb(*out.vdb, grids, fileMeta, o.compression);
    outputs.commit();

    printSummary(o, *source, build, report);
    if (slab)
        std::printf("slab %d of %d: slices %d-%d (merge all %d with `scanvdb merge`)\n",
                    slab->index, slab->count, build.slices->begin, build.slices->end - 1,
                    slab->count);
    std::fputs(extra.c_str(), stdout);
}

} // namespace

void addConvertCommand(CLI::App& app) {
    auto opt = std::make_shared<ConvertOptions>();
    CLI::App* cmd = app.add_subcommand("convert", "Convert a scan (mosaic, slice stack, raw, .den) "
                                                  "to a sparse OpenVDB float grid");
    cmd->add_option("input", opt->inputs,
                    "Mosaic image, slice directory, slice files (sorted by name, numbers by value, "
                    "like a directory), raw, .den, DICOM, NIfTI or NRRD")
        ->required();
    cmd->add_option("-o,--output", opt->output, "Output .vdb file")->required();
    addScanInputOptions(*cmd, *opt);
    auto* labelsOpt =
        cmd->add_option("--labels", opt->labels,
                        "Segmentation: one fog grid (1 inside) per non-zero label, named from a "
                        "lookup table (ITK-SNAP, FreeSurfer or CSV value,name) when given")
            ->expected(0, 1);
    addEnumOption(
        cmd, "--compression", opt->compression, store::kCompressionNames,
        "VDB compression (zip: refused, OpenVDB drops it for fog volumes and level sets)");
    cmd->add_flag("--half", opt->half, "Save values as half float (half the file)");
    cmd->add_flag("--rgb", opt->rgb,
                  "Colour scans (RGB stacks, mosaics): add the Vec3 grid 'color' (linear RGB, "
                  "half float) active where 'density' (luma, or --channel) is");
    cmd->add_option("--slab", opt->slab,
                    "Convert only slab K of N (K from 0; z-ranges of whole 8-slice layers) into "
                    "a partial .vdb for `scanvdb merge` (docs/SCALE.md)");
    cmd->add_flag("-f,--force", opt->force, "Overwrite existing outputs");
    auto* interchange =
        cmd->add_option_group("interchange", "Grids and files for Blender, Houdini "
                                             "and GPU renderers (docs/INTERCHANGE.md)");
    interchange
        ->add_option("--levelset", opt->levelSetIso,
                     "Add the level set 'surface' (negative inside) of iso-value ISO")
        ->check(kFinite);
    interchange->add_option("--mesh", opt->mesh, "Write the iso-surface as a mesh (.obj or .ply)");
    interchange
        ->add_option("--mesh-iso", opt->meshIso, "Iso-value of --mesh (default: --levelset's)")
        ->check(kFinite);
    interchange
        ->add_option("--adaptivity", opt->adaptivity,
                     "Mesh simplification: 0 keeps every voxel's quad, 1 merges most")
        ->check(kFinite & CLI::Range(0.0, 1.0))
        ->capture_default_str();
    interchange->add_option("--nanovdb", opt->nanovdb,
                            "Also write the float grids as NanoVDB (.nvdb)");
    interchange->add_flag("--normals", opt->normals,
                          "Add the Vec3 grid 'normal': outward unit normals -grad/|grad| (world)");
    addEnumOption(interchange, "--up", opt->up, volume::kUpAxisNames,
                  "World up axis: z (scanvdb, Blender) or y (Houdini; turns the world so the "
                  "scan's z becomes +Y)");
    cmd->footer("Examples:\n"
                "  scanvdb convert skull.png --tile 256x256 --slices 100 -o skull.vdb\n"
                "  scanvdb convert slices/ --spacing 0.5,0.5,2.5 -o ct.vdb\n"
                "  scanvdb convert ct.raw --raw 512,512,300 --type i16 --raw-values "
                "--threshold -500 -o ct.vdb\n"
                "  scanvdb convert brainsmall.den -o head.vdb\n"
                "  scanvdb convert slices/ --slab 0/2 -o part0.vdb   (then 1/2, then merge)\n"
                "  scanvdb convert brainsmall.den --levelset 0.3 --mesh head.obj --nanovdb "
                "head.nvdb --normals -o head.vdb");
    cmd->callback([opt, labelsOpt] {
        opt->labelsGiven = labelsOpt->count() > 0;
        runConvert(*opt);
    });
}

} // namespace scanvdb::cli
