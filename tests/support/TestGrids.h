#pragma once

/// @file TestGrids.h
/// @brief Small grids that several render tests build the same way.

#include <scanvdb/analysis/AnalyticScene.h>

#include <openvdb/openvdb.h>

#include <vector>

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

/// A Gaussian blob of radius 5 centred in a 25^3 box, and a copy of its leaves moved by
/// @a offset voxels on every axis (a multiple of 8: whole leaves).
inline openvdb::FloatGrid::Ptr blobAndCopy(int offset) {
    auto grid = analysis::makeGaussianBlob(5.0, {12, 12, 12}, openvdb::Coord(25));
    std::vector<openvdb::FloatTree::LeafNodeType*> copies;
    for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
        copies.push_back(new openvdb::FloatTree::LeafNodeType(*leaf));
        copies.back()->setOrigin(leaf->origin() + openvdb::Coord(offset));
    }
    for (auto* leaf : copies)
        grid->tree().addLeaf(leaf);
    return grid;
}

} // namespace scanvdb::test
