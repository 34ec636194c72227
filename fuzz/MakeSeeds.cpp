/// Writes the seed corpus of every fuzz target from the samples: crops of the MRI head's
/// mosaic as PNG/TIFF/JPEG slices and mosaics, a crop of its .den file (and as raw), slice
/// names, small .vdb files of the head (fog and level set, Blosc and uncompressed, half), and
/// DICOM, NIfTI and NRRD volumes of the crop (ScanSeeds.cpp).
/// Usage: fuzz_make_seeds SAMPLES_DIR OUT_DIR   (OUT_DIR/<Target>/ per target)

#include <scanvdb/store/VdbFile.h>

#include <OpenImageIO/imageio.h>
#include <openvdb/tools/LevelSetSphere.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace scanvdb::fuzz {
void writeScanSeeds(const fs::path& out, const fs::path& scratch,
                    const std::function<unsigned char(int, int, int)>& voxel);
}

namespace {

std::vector<unsigned char> slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const fs::path& p, const std::vector<unsigned char>& prefix,
          const std::vector<unsigned char>& bytes) {
    fs::create_directories(p.parent_path());
    std::ofstream out(p, std::ios::binary);
    out.write(reinterpret_cast<const char*>(prefix.data()), std::streamsize(prefix.size()));
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
}

void writeImage(const fs::path& p, int w, int h, const std::vector<unsigned char>& px,
                int channels = 1) {
    auto out = OIIO::ImageOutput::create(p.string());
    OIIO::ImageSpec spec(w, h, channels, OIIO::TypeDesc::UINT8);
    if (!out || !out->open(p.string(), spec) || !out->write_image(OIIO::TypeDesc::UINT8, px.data()))
        throw std::runtime_error("cannot write " + p.string());
    out->close();
}

} // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: fuzz_make_seeds SAMPLES_DIR OUT_DIR\n");
        return 2;
    }
    const fs::path samples = argv[1], out = argv[2], scratch = out / "scratch";
    fs::create_directories(scratch);
    openvdb::initialize();

    // The MRI head as a volume: the .den file's samples after its 62-byte header.
    const std::vector<unsigned char> den = slurp(samples / "brainsmall.den");
    const int nx = 128, ny = 128, nz = 84;
    if (den.size() != 62u + std::size_t(nx) * ny * nz) {
        std::fprintf(stderr, "fuzz_make_seeds: unexpected %s\n",
                     (samples / "brainsmall.den").c_str());
        return 1;
    }
    auto voxel = [&](int i, int j, int k) { return den[62 + (std::size_t(k) * ny + j) * nx + i]; };

    // A 16x16x8 crop around the middle, every 4th voxel: slices of 16x16 pixels.
    const int cx = 16, cy = 16, cz = 8;
    auto crop = [&](int i, int j, int k) { return voxel(i * 4 + 32, j * 4 + 32, k * 4 + 26); };
    std::vector<unsigned char> slice(cx * cy), volume;
    for (int k = 0; k < cz; ++k)
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i)
                volume.push_back(crop(i, j, k));
    for (int j = 0; j < cy; ++j)
        for (int i = 0; i < cx; ++i)
            slice[j * cx + i] = crop(i, j, cz / 2);

    // FuzzImage: [extension index] + file (0 .png, 1 .tif, 2 .jpg, 3 .bmp); the slice in grey
    // read as the density reads it, and in colour (the slice, its negative and its half in R,
    // G and B) read as the colour pass reads it (extension index + 6).
    const char* exts[] = {".png", ".tif", ".jpg", ".bmp"};
    std::vector<unsigned char> colour;
    for (unsigned char v : slice)
        colour.insert(colour.end(),
                      {v, static_cast<unsigned char>(255 - v), static_cast<unsigned char>(v / 2)});
    for (unsigned char e = 0; e < 4; ++e) {
        const fs::path img = scratch / (std::string("slice") + exts[e]);
        writeImage(img, cx, cy, slice);
        spit(out / "FuzzImage" / (std::string("slice") + exts[e]), {e}, slurp(img));
        writeImage(img, cx, cy, colour, 3);
        spit(out / "FuzzImage" / (std::string("rgb") + exts[e]),
             {static_cast<unsigned char>(e + 6)}, slurp(img));
    }
    // FuzzMosaic: [flags, tile w, tile h, slices] + a 4x2 mosaic of the crop's slices.
    std::vector<unsigned char> mosaic(std::size_t(4 * cx) * 2 * cy);
    for (int k = 0; k < cz; ++k)
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i)
                mosaic[std::size_t((k / 4) * cy + j) * 4 * cx + (k % 4) * cx + i] = crop(i, j, k);
    for (const char* ext : {".png", ".tif"}) {
        const fs::path img = scratch / (std::string("mosaic") + ext);
        writeImage(img, 4 * cx, 2 * cy, mosaic);
        const unsigned char tif = std::strcmp(ext, ".tif") == 0 ? 2 : 0;
        spit(out / "FuzzMosaic" / (std::string("tiles") + ext), {tif, cx, cy, cz}, slurp(img));
        spit(out / "FuzzMosaic" / (std::string("counts") + ext), {uint8_t(tif | 1), 4, 2, 0},
             slurp(img));
    }
    // FuzzDen: the .den header with the crop's dimensions and voxel count, then the crop.
    std::vector<unsigned char> header(den.begin(), den.begin() + 62);
    auto put16 = [&](int field, int v) {
        header[2 * field] = uint8_t(v & 255);
        header[2 * field + 1] = uint8_t(v >> 8);
    };
    put16(25, cx);
    put16(26, cy);
    put16(27, cz);
    const uint32_t count = cx * cy * cz;
    std::memcpy(&header[58], &count, 4);
    spit(out / "FuzzDen" / "crop.den", header, volume);
    // FuzzRaw: [flags, nx-1, ny-1, nz-1, header bytes, unused] + samples.
    spit(out / "FuzzRaw" / "crop-u8.raw", {0, cx - 1, cy - 1, cz - 1, 0, 0}, volume);
    std::vector<unsigned char> wide;
    for (unsigned char v : volume) {
        wide.push_back(v);
        wide.push_back(uint8_t(v >> 4));
    }
    spit(out / "FuzzRaw" / "crop-u16be-derived.raw",
         {uint8_t(1 | 4 | 0x80), cx - 1, cy - 1, 0, 0, 0}, wide);
    // FuzzStack: slice names.
    const std::string names[] = {"s1.png\ns2.png\ns10.png\ns9.png\n",
                                 "slice_007.tif\nslice_0010.tif\n.hidden.png\nnotes.txt\n",
                                 "a01b2.jpg\na1b10.jpg\na1b2.jpg\nA1.PNG\n"};
    for (int i = 0; i < 3; ++i)
        spit(out / "FuzzStack" / ("names" + std::to_string(i)), {},
             std::vector<unsigned char>(names[i].begin(), names[i].end()));
    // FuzzVdb: the crop as a fog volume (also saved as half), a level set sphere, Blosc and
    // uncompressed, as scanvdb writes them.
    auto fog = openvdb::FloatGrid::create(0.f);
    fog->setName("density");
    fog->setGridClass(openvdb::GRID_FOG_VOLUME);
    auto acc = fog->getAccessor();
    for (int k = 0; k < cz; ++k)
        for (int j = 0; j < cy; ++j)
            for (int i = 0; i < cx; ++i)
                if (crop(i, j, k) > 12)
                    acc.setValueOn(openvdb::Coord(i, j, k), crop(i, j, k) / 255.f);
    auto half = fog->deepCopy();
    half->setName("half");
    half->setSaveFloatAsHalf(true);
    auto sphere = openvdb::tools::createLevelSetSphere<openvdb::FloatGrid>(5.f, openvdb::Vec3f(8.f),
                                                                           1.f, 2.f);
    sphere->setName("surface");
    using scanvdb::store::Compression;
    for (auto c : {Compression::Blosc, Compression::None}) {
        const std::string tag = c == Compression::Blosc ? "blosc" : "none";
        const openvdb::GridPtrVec sets[] = {{fog}, {half}, {sphere}};
        const char* names2[] = {"fog", "half", "levelset"};
        for (int s = 0; s < 3; ++s) {
            const fs::path v = scratch / (std::string(names2[s]) + "-" + tag + ".vdb");
            scanvdb::store::writeVdb(v, sets[s], openvdb::MetaMap(), {c, true});
            spit(out / "FuzzVdb" / v.filename(), {}, slurp(v));
        }
    }
    // FuzzDicom, FuzzNifti, FuzzNrrd: the crop in each scanner format.
    scanvdb::fuzz::writeScanSeeds(out, scratch, crop);
    fs::remove_all(scratch);
    return 0;
}
