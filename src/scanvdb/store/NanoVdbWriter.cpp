/// @file NanoVdbWriter.cpp
/// @brief OpenToNanoVDB and NanoVDB's file writer, instantiated for float grids only.

#include <scanvdb/store/NanoVdbWriter.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/OutputSet.h>

#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>

namespace scanvdb::store {

void writeNanoVdb(core::PendingOutput& out,
                  const std::vector<openvdb::FloatGrid::ConstPtr>& grids) {
    const std::string name = out.target().string();
    std::vector<nanovdb::GridHandle<nanovdb::HostBuffer>> handles;
    try {
        for (const auto& grid : grids) {
            handles.push_back(nanovdb::openToNanoVDB<nanovdb::HostBuffer, openvdb::FloatTree>(
                *grid, nanovdb::StatsMode::All, nanovdb::ChecksumMode::Full));
        }
    } catch (const std::exception& e) {
        throw Error(name, std::string("cannot convert to NanoVDB: ") + e.what());
    }
    core::CheckedFile& file = out.open();
    try {
        // Uncompressed: Debian's NanoVDB is built without Blosc, so its tools read no other.
        nanovdb::io::writeGrids<nanovdb::HostBuffer, std::vector>(file.stream(), handles,
                                                                  nanovdb::io::Codec::NONE);
    } catch (const Error&) {
        throw;
    } catch (const std::exception& e) {
        if (file.failed())
            out.finish();
        throw Error(name, std::string("cannot write NanoVDB: ") + e.what());
    }
    out.finish();
}

void writeNanoVdb(const std::filesystem::path& path,
                  const std::vector<openvdb::FloatGrid::ConstPtr>& grids, bool overwrite) {
    core::OutputSet outputs(overwrite);
    writeNanoVdb(outputs.add(path), grids);
    outputs.commit();
}

} // namespace scanvdb::store
