#pragma once

/// @file TestGrids.h
/// @brief Small grids that several render tests build the same way.

#include <openvdb/openvdb.h>

namespace scanvdb::test {

/// A sheet of 1s one voxel thick at y = @a y across x, z in [0, n), in zeros that fill the
/// whole n^3 box as active voxels (so the box, not the sheet, is what a ray clips to).
inline openvdb::FloatGrid::Ptr oneVoxelSheet(int n = 16, int y = 8) {
    auto sheet = openvdb::FloatGrid::create(0.f);
    sheet->denseFill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(n - 1)), 0.f, true);
    auto acc = sheet->getAccessor();
    for (int i = 0; i < n; ++i)
        for (int k = 0; k < n; ++k)
            acc.setValueOn(openvdb::Coord(i, y, k), 1.f);
    return sheet;
}

} // namespace scanvdb::test
