/// Raw volumes: the first six bytes choose the layout (dimensions, sample type, byte order,
/// header size; bit 7 of the first byte derives nz from the file size), the rest is the file.

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/RawReader.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    if (size < 6)
        return 0;
    static const io::SampleType kTypes[] = {io::SampleType::UInt8, io::SampleType::UInt16,
                                            io::SampleType::Int16, io::SampleType::Float};
    static const std::size_t kBytes[] = {1, 2, 2, 4};
    io::RawLayout layout;
    const int t = data[0] & 3;
    layout.type = kTypes[t];
    layout.endian = (data[0] & 4) ? io::Endian::Big : io::Endian::Little;
    layout.headerBytes = data[4];
    layout.nx = data[1] % 64 + (data[0] & 8 ? 0 : 1); // 0 now and then: must be refused
    layout.ny = data[2] % 64 + 1;
    layout.nz = data[3] % 64 + 1;
    const std::size_t payload = size - 6;
    if ((data[0] & 0x80) && layout.nx > 0 && payload > layout.headerBytes)
        layout.nz =
            int((payload - layout.headerBytes) / (std::size_t(layout.nx) * layout.ny * kBytes[t]));
    const std::string path = fuzz::writeScratch("volume.raw", data + 6, payload);
    try {
        io::RawReader reader(path, layout);
        fuzz::readAll(reader);
    } catch (const Error&) {
    }
    return 0;
}
