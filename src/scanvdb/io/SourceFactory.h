#pragma once

/// @file SourceFactory.h
/// @brief Picks the reader for what the user named: the one place new formats plug in.

#include <scanvdb/io/DicomReader.h>
#include <scanvdb/io/ImageFile.h>
#include <scanvdb/io/MosaicReader.h>
#include <scanvdb/io/RawReader.h>
#include <scanvdb/io/VolumeSource.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace scanvdb::io {

struct SourceOptions {
    std::vector<std::string> inputs; ///< one image, one .den/.raw file, a directory or slices
    MosaicLayout mosaic;             ///< used when any tile option is set
    std::optional<RawLayout> raw;    ///< set by --raw X,Y,Z
    ChannelChoice channel = ChannelChoice::Auto;
    DicomOptions dicom; ///< series choice and gap policy of a DICOM folder
    int volume = -1;    ///< the time point of a 4D NIfTI; -1: the file must be 3D

    bool isMosaic() const {
        return mosaic.tileWidth > 0 || mosaic.tileHeight > 0 || mosaic.columns > 0 ||
               mosaic.rows > 0;
    }
};

/// Opens the reader the options describe:
/// --raw given: a raw volume; one input ending in .den: VolPack; .nii(.gz)/.hdr: NIfTI;
/// .nrrd/.nhdr: NRRD; one DICOM file, or a directory holding DICOM files: a DICOM series; tile
/// options: a mosaic; a directory or several files: a stack. A single image without tile options is
/// refused, since a silent one-slice volume is rarely what was meant.
std::unique_ptr<VolumeSource> openSource(const SourceOptions& options);

} // namespace scanvdb::io
