/// @file NanoVdbWriter.cpp
/// @brief OpenToNanoVDB and NanoVDB's file writer, instantiated for float grids only.

#include <scanvdb/store/NanoVdbWriter.h>

#include <scanvdb/core/Error.h>
#include <scanvdb/core/AtomicOutput.h>

#include <nanovdb/util/IO.h>
#include <nanovdb/util/OpenToNanoVDB.h>

namespace scanvdb::store {

void writeNanoVdb(const std::filesystem::path& path,
                  const std::vector<openvdb::FloatGrid::ConstPtr>& grids, bool overwrite)
{
    core::AtomicOutput out(path, overwrite);
    try {
        std::vector<nanovdb::GridHandle<nanovdb::HostBuffer>> handles;
        for (const auto& grid : grids) {
            handles.push_back(nanovdb::openToNanoVDB<nanovdb::HostBuffer, openvdb::FloatTree>(
                *grid, nanovdb::StatsMode::All, nanovdb::ChecksumMode::Full));
        }
        // Uncompressed: Debian's NanoVDB is built without Blosc, so its tools read no other.
        nanovdb::io::writeGrids<nanovdb::HostBuffer, std::vector>(out.tempPath().string(), handles,
                                                                  nanovdb::io::Codec::NONE);
    } catch (const std::exception& e) {
        throw Error(path.string(), std::string("cannot write NanoVDB: ") + e.what());
    }
    out.commit();
}

} // namespace scanvdb::store
