/// The seeds of FuzzDicom, FuzzNifti and FuzzNrrd (fuzz/MakeSeeds.cpp calls it): small volumes
/// of the MRI head's crop in every layout the readers take. DICOM files are written element by
/// element here (explicit and implicit VR), compressed ones through GDCM, NIfTI through
/// niftilib, NRRD headers as text. Every seed's files are opened and read through openSource
/// before they are kept, so that the fuzzers start from inputs that parse.

#include "FuzzSupport.h"

#include <scanvdb/io/SourceFactory.h>

#include <gdcmImageChangeTransferSyntax.h>
#include <gdcmImageReader.h>
#include <gdcmImageWriter.h>
#include <nifti2_io.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace scanvdb::fuzz {

namespace {

using Bytes = std::string;
using Voxel = std::function<unsigned char(int, int, int)>;

Bytes slurpFile(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spitFile(const fs::path& p, const Bytes& bytes) {
    fs::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

/// Opens @a path as `convert` does and reads all of it; throws when it does not parse.
void mustRead(const fs::path& path, const io::DicomOptions& dicom = {}) {
    io::SourceOptions options;
    options.inputs = {path.string()};
    options.dicom = dicom;
    readAll(*io::openSource(options));
}

void le16(Bytes& b, unsigned v) {
    b += char(v & 255);
    b += char(v >> 8 & 255);
}
void le32(Bytes& b, std::uint32_t v) {
    le16(b, v & 0xffff);
    le16(b, v >> 16);
}

/// DICOM elements, in explicit or implicit VR little endian.
struct Elements {
    bool implicitVr = false;
    Bytes bytes;

    Elements& add(unsigned group, unsigned element, const char* vr, Bytes value) {
        if (value.size() % 2)
            value += (vr[0] == 'U' && vr[1] == 'I') || vr[0] == 'O' ? '\0' : ' ';
        le16(bytes, group);
        le16(bytes, element);
        const Bytes v(vr);
        const bool longForm = v == "OB" || v == "OW" || v == "SQ" || v == "UN" || v == "UT";
        if (implicitVr) {
            le32(bytes, std::uint32_t(value.size()));
        } else {
            bytes += v;
            if (longForm) {
                le16(bytes, 0);
                le32(bytes, std::uint32_t(value.size()));
            } else {
                le16(bytes, unsigned(value.size()));
            }
        }
        bytes += value;
        return *this;
    }
    Elements& us(unsigned group, unsigned element, unsigned v) {
        Bytes b;
        le16(b, v);
        return add(group, element, "US", b);
    }
    /// A sequence of defined length holding @a items.
    Elements& sq(unsigned group, unsigned element, const std::vector<Elements>& items) {
        Bytes body;
        for (const Elements& item : items) {
            le16(body, 0xfffe);
            le16(body, 0xe000);
            le32(body, std::uint32_t(item.bytes.size()));
            body += item.bytes;
        }
        return add(group, element, "SQ", body);
    }
};

struct Slice {
    std::string series = "1.2.826.0.1.3680043.2.1125.1";
    double z = 0.0;
    int frames = 1; ///< more than 1: an enhanced image, one frame per slice from z on
    bool implicitVr = false;
};

/// One DICOM file ("DICM" first: FuzzDicom adds the preamble) of 16x16 u16 samples.
Bytes dicomFile(const Slice& s, const Voxel& voxel, int k0) {
    const char* ts = s.implicitVr ? "1.2.840.10008.1.2" : "1.2.840.10008.1.2.1";
    const char* sopClass =
        s.frames > 1 ? "1.2.840.10008.5.1.4.1.1.2.1" : "1.2.840.10008.5.1.4.1.1.2";
    const std::string instance = s.series + "." + std::to_string(k0 + 100);
    Elements meta;
    meta.add(0x0002, 0x0001, "OB", Bytes("\0\1", 2))
        .add(0x0002, 0x0002, "UI", sopClass)
        .add(0x0002, 0x0003, "UI", instance)
        .add(0x0002, 0x0010, "UI", ts)
        .add(0x0002, 0x0012, "UI", "1.2.826.0.1.3680043.2.1125.99");
    Elements group;
    le32(group.bytes, std::uint32_t(meta.bytes.size()));
    Elements head;
    head.add(0x0002, 0x0000, "UL", group.bytes);

    const int n = 16;
    auto pos = [&](double z) { return "-7.5\\-7.5\\" + std::to_string(z); };
    Elements ds;
    ds.implicitVr = s.implicitVr;
    ds.add(0x0008, 0x0016, "UI", sopClass)
        .add(0x0008, 0x0018, "UI", instance)
        .add(0x0008, 0x0060, "CS", "CT")
        .add(0x0010, 0x0010, "PN", "Fuzz^Seed")
        .add(0x0018, 0x0050, "DS", "1.5")
        .add(0x0020, 0x000d, "UI", "1.2.826.0.1.3680043.2.1125.7")
        .add(0x0020, 0x000e, "UI", s.series)
        .add(0x0020, 0x0013, "IS", std::to_string(k0 + 1));
    if (s.frames == 1)
        ds.add(0x0020, 0x0032, "DS", pos(s.z)).add(0x0020, 0x0037, "DS", "1\\0\\0\\0\\1\\0");
    ds.us(0x0028, 0x0002, 1).add(0x0028, 0x0004, "CS", "MONOCHROME2");
    if (s.frames > 1)
        ds.add(0x0028, 0x0008, "IS", std::to_string(s.frames));
    ds.us(0x0028, 0x0010, n).us(0x0028, 0x0011, n);
    if (s.frames == 1)
        ds.add(0x0028, 0x0030, "DS", "1\\1");
    ds.us(0x0028, 0x0100, 16).us(0x0028, 0x0101, 16).us(0x0028, 0x0102, 15).us(0x0028, 0x0103, 0);
    ds.add(0x0028, 0x1052, "DS", "-1024").add(0x0028, 0x1053, "DS", "1");
    if (s.frames > 1) {
        Elements measures, orientation, shared;
        measures.add(0x0018, 0x0050, "DS", "1.5").add(0x0028, 0x0030, "DS", "1\\1");
        orientation.add(0x0020, 0x0037, "DS", "1\\0\\0\\0\\1\\0");
        shared.sq(0x0020, 0x9116, {orientation}).sq(0x0028, 0x9110, {measures});
        std::vector<Elements> perFrame;
        for (int f = 0; f < s.frames; ++f) {
            Elements position, item;
            position.add(0x0020, 0x0032, "DS", pos(s.z + 1.5 * f));
            item.sq(0x0020, 0x9113, {position});
            perFrame.push_back(item);
        }
        ds.sq(0x5200, 0x9229, {shared}).sq(0x5200, 0x9230, perFrame);
    }
    Bytes pixels;
    for (int f = 0; f < s.frames; ++f)
        for (int j = 0; j < n; ++j)
            for (int i = 0; i < n; ++i)
                le16(pixels, voxel(i, j, k0 + f) * 8u);
    ds.add(0x7fe0, 0x0010, "OW", pixels);
    return "DICM" + head.bytes + meta.bytes + ds.bytes;
}

/// @a file (with its preamble) recompressed by GDCM to @a syntax, without the preamble.
Bytes recompressed(const fs::path& file, gdcm::TransferSyntax::TSType syntax) {
    gdcm::ImageReader reader;
    reader.SetFileName(file.c_str());
    if (!reader.Read())
        throw std::runtime_error("GDCM cannot read the seed " + file.string());
    gdcm::ImageChangeTransferSyntax change;
    change.SetTransferSyntax(syntax);
    change.SetInput(reader.GetImage());
    if (!change.Change())
        throw std::runtime_error("GDCM cannot compress the seed " + file.string());
    gdcm::ImageWriter writer;
    writer.SetFile(reader.GetFile());
    writer.SetImage(change.GetOutput());
    const fs::path out = file.string() + ".compressed";
    writer.SetFileName(out.c_str());
    if (!writer.Write())
        throw std::runtime_error("GDCM cannot write " + out.string());
    return slurpFile(out).substr(128);
}

/// A FuzzDicom input: the option byte, then the files; each is checked to read.
void dicomSeed(const fs::path& out, const fs::path& scratch, const std::string& name,
               unsigned char flags, const std::vector<Bytes>& files) {
    const fs::path dir = scratch / ("dicom-" + name);
    Bytes input(1, char(flags));
    for (std::size_t i = 0; i < files.size(); ++i) {
        spitFile(dir / ("IM" + std::to_string(i)), Bytes(128, '\0') + files[i]);
        input += (i ? kNextFile : "") + files[i];
    }
    io::DicomOptions options;
    options.allowGaps = flags & 1;
    if (flags & 4)
        options.series = "2";
    mustRead(files.size() == 1 && !(flags & 2) ? dir / "IM0" : dir, options);
    spitFile(out / "FuzzDicom" / name, input);
}

void dicomSeeds(const fs::path& out, const fs::path& scratch, const Voxel& voxel) {
    std::vector<Bytes> series;
    for (int k = 0; k < 3; ++k)
        series.push_back(dicomFile({"1.2.826.0.1.3680043.2.1125.1", 1.5 * k}, voxel, k));
    dicomSeed(out, scratch, "series", 0, series);
    dicomSeed(out, scratch, "single", 0, {series[1]});
    Slice implicit{"1.2.826.0.1.3680043.2.1125.1", 0.0, 1, true};
    dicomSeed(out, scratch, "implicit-vr", 2, {dicomFile(implicit, voxel, 0)});
    // A gap (slice 2 missing, filled), a second series and a file that is not DICOM.
    Slice far{"1.2.826.0.1.3680043.2.1125.1", 4.5};
    Slice other{"1.2.826.0.1.3680043.2.1125.2", 0.0};
    dicomSeed(out, scratch, "gap-filled", 1, {series[0], series[1], dicomFile(far, voxel, 3)});
    dicomSeed(out, scratch, "second-series", 4,
              {series[0], series[1], dicomFile(other, voxel, 4), "not a DICOM file\n"});
    dicomSeed(out, scratch, "multiframe", 0,
              {dicomFile({"1.2.826.0.1.3680043.2.1125.3", 0.0, 4}, voxel, 0)});
    const fs::path plain = scratch / "dicom-single" / "IM0";
    dicomSeed(out, scratch, "rle", 0, {recompressed(plain, gdcm::TransferSyntax::RLELossless)});
    dicomSeed(out, scratch, "jpeg-lossless", 0,
              {recompressed(plain, gdcm::TransferSyntax::JPEGLosslessProcess14_1)});
    dicomSeed(out, scratch, "jpeg-ls", 0,
              {recompressed(plain, gdcm::TransferSyntax::JPEGLSLossless)});
    dicomSeed(out, scratch, "jpeg2000", 0,
              {recompressed(plain, gdcm::TransferSyntax::JPEG2000Lossless)});
}

/// A NIfTI file of the crop (16x16x8, @a volumes time points) through niftilib.
fs::path writeNifti(const fs::path& path, int type, int datatype, int volumes, const Voxel& voxel) {
    const int64_t dims[8] = {volumes > 1 ? 4 : 3, 16, 16, 8, volumes, 1, 1, 1};
    nifti_image* nim = nifti_make_new_nim(dims, datatype, 1);
    if (!nim)
        throw std::runtime_error("niftilib cannot make a seed image");
    nim->pixdim[1] = nim->dx = 1.0;
    nim->pixdim[2] = nim->dy = 1.0;
    nim->pixdim[3] = nim->dz = 1.5;
    nim->sform_code = 1;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            nim->sto_xyz.m[r][c] = r == c ? (r == 2 ? 1.5 : 1.0) : 0.0;
    nim->sto_xyz.m[0][3] = -7.5;
    if (datatype == DT_FLOAT64) {
        nim->scl_slope = 2.0;
        nim->scl_inter = -10.0;
    }
    for (int64_t q = 0; q < int64_t(nim->nvox); ++q) {
        const int i = int(q % 16), j = int(q / 16 % 16), k = int(q / 256 % 8);
        const double v = voxel(i, j, k) + double(q / 2048);
        switch (datatype) {
        case DT_UINT8:
            static_cast<std::uint8_t*>(nim->data)[q] = std::uint8_t(v);
            break;
        case DT_INT16:
            static_cast<std::int16_t*>(nim->data)[q] = std::int16_t(v * 4 - 300);
            break;
        case DT_FLOAT32:
            static_cast<float*>(nim->data)[q] = float(v / 255);
            break;
        default:
            static_cast<double*>(nim->data)[q] = v;
        }
    }
    if (type == NIFTI_FTYPE_NIFTI2_1) {
        // niftilib's own writer leaves a NIfTI-2 file without its header: the header from
        // niftilib, the file from here (540 bytes of header, 4 of no extensions, the samples).
        nifti_2_header hdr;
        if (nifti_convert_nim2n2hdr(nim, &hdr))
            throw std::runtime_error("niftilib cannot make a NIfTI-2 header");
        hdr.vox_offset = 544;
        std::memcpy(hdr.magic, "n+2\0\r\n\032\n", 8);
        Bytes file(reinterpret_cast<const char*>(&hdr), sizeof(hdr));
        file.append(4, '\0');
        file.append(static_cast<const char*>(nim->data), nim->nvox * std::size_t(nim->nbyper));
        spitFile(path, file);
    } else {
        if (nifti_set_filenames(nim, path.c_str(), 0, 1))
            throw std::runtime_error("niftilib cannot name " + path.string());
        nim->nifti_type = type; // after the names, which set a type from the extension
        nifti_image_write(nim);
    }
    nifti_image_free(nim);
    return path;
}

void niftiSeed(const fs::path& out, const std::string& name, unsigned char flags,
               const fs::path& file, const Bytes& bytes) {
    io::SourceOptions options;
    options.inputs = {file.string()};
    options.volume = ((flags >> 2) & 3) - 1;
    readAll(*io::openSource(options));
    spitFile(out / "FuzzNifti" / name, Bytes(1, char(flags)) + bytes);
}

void niftiSeeds(const fs::path& out, const fs::path& scratch, const Voxel& voxel) {
    nifti_set_debug_level(0);
    const fs::path u8 = writeNifti(scratch / "u8.nii", NIFTI_FTYPE_NIFTI1_1, DT_UINT8, 1, voxel);
    niftiSeed(out, "u8.nii", 0, u8, slurpFile(u8));
    const fs::path i16 = writeNifti(scratch / "i16.nii", NIFTI_FTYPE_NIFTI1_1, DT_INT16, 1, voxel);
    const fs::path gz =
        writeNifti(scratch / "i16.nii.gz", NIFTI_FTYPE_NIFTI1_1, DT_INT16, 1, voxel);
    niftiSeed(out, "i16-gzipped-here.nii", 1, gz, slurpFile(i16));
    niftiSeed(out, "i16.nii.gz", 2, gz, slurpFile(gz));
    const fs::path f4d =
        writeNifti(scratch / "f32-4d.nii", NIFTI_FTYPE_NIFTI1_1, DT_FLOAT32, 2, voxel);
    niftiSeed(out, "f32-4d-volume1.nii", 2 << 2, f4d, slurpFile(f4d));
    const fs::path n2 =
        writeNifti(scratch / "f64-nifti2.nii", NIFTI_FTYPE_NIFTI2_1, DT_FLOAT64, 1, voxel);
    niftiSeed(out, "f64-nifti2.nii", 0, n2, slurpFile(n2));
    const fs::path pair =
        writeNifti(scratch / "pair.hdr", NIFTI_FTYPE_NIFTI1_2, DT_INT16, 1, voxel);
    niftiSeed(out, "pair.hdr", 3, pair,
              slurpFile(pair) + kNextFile + slurpFile(scratch / "pair.img"));
}

/// A FuzzNrrd input: flags, the header, and after the mark the samples (which the fuzz target
/// gzips when flags bit 1 is set); checked through files written here as the target does.
void nrrdSeed(const fs::path& out, const fs::path& scratch, const std::string& name,
              unsigned char flags, const Bytes& header, const Bytes& samples) {
    const bool detached = flags & 1, gzip = flags & 2;
    Bytes data = samples;
    if (gzip)
        data = slurpFile(writeScratchGzip(
            "nrrd-seed.gz", reinterpret_cast<const std::uint8_t*>(samples.data()), samples.size()));
    const fs::path dir = scratch / ("nrrd-" + name);
    const fs::path file = dir / (detached ? "volume.nhdr" : "volume.nrrd");
    if (detached) {
        spitFile(file, header);
        spitFile(dir / "data.raw", data);
    } else {
        spitFile(file, header + data);
    }
    mustRead(file);
    spitFile(out / "FuzzNrrd" / name, Bytes(1, char(flags)) + header + kNextFile + samples);
}

void nrrdSeeds(const fs::path& out, const fs::path& scratch, const Voxel& voxel) {
    Bytes u8, s16be, f32;
    for (int k = 0; k < 8; ++k)
        for (int j = 0; j < 16; ++j)
            for (int i = 0; i < 16; ++i) {
                const unsigned v = voxel(i, j, k);
                u8 += char(v);
                const unsigned s = (v * 4 + 65536 - 300) & 0xffff;
                s16be += char(s >> 8);
                s16be += char(s & 255);
                const float f = float(v) / 255.f;
                f32.append(reinterpret_cast<const char*>(&f), 4);
            }
    const Bytes common = "sizes: 16 16 8\nkinds: domain domain domain\n";
    const Bytes space =
        "space directions: (1,0,0) (0,1,0) (0,0,1.5)\nspace origin: (-7.5,-7.5,0)\n";
    nrrdSeed(out, scratch, "u8-raw.nrrd", 0,
             "NRRD0004\ntype: uchar\ndimension: 3\nspace: left-posterior-superior\n" + common +
                 space + "encoding: raw\n\n",
             u8);
    nrrdSeed(out, scratch, "s16-gzip-ras.nrrd", 2,
             "NRRD0004\ntype: short\ndimension: 3\nspace: right-anterior-superior\n" + common +
                 space + "endian: big\nencoding: gzip\n\n",
             s16be);
    nrrdSeed(out, scratch, "s16be-detached.nhdr", 1,
             "NRRD0004\n# detached\ntype: short\ndimension: 3\nspace: LAS\n" + common + space +
                 "endian: big\nencoding: raw\ndata file: data.raw\n",
             s16be);
    nrrdSeed(out, scratch, "f32-gzip-detached.nhdr", 3,
             "NRRD0005\ntype: float\ndimension: 3\n" + common +
                 "spacings: 1 1 1.5\nendian: little\nencoding: gz\nbyte skip: 0\n"
                 "data file: ./data.raw\n",
             f32);
}

} // namespace

void writeScanSeeds(const fs::path& out, const fs::path& scratch,
                    const std::function<unsigned char(int, int, int)>& voxel) {
    dicomSeeds(out, scratch, voxel);
    niftiSeeds(out, scratch, voxel);
    nrrdSeeds(out, scratch, voxel);
}

} // namespace scanvdb::fuzz
