#include <scanvdb/io/VolumeSource.h>

#include <cmath>
#include <stdexcept>
#include <vector>

namespace scanvdb::io {

bool isIntegerType(SampleType type) {
    return type != SampleType::Half && type != SampleType::Float;
}

double typeMaximum(SampleType type) {
    switch (type) {
    case SampleType::UInt8:
        return 255.0;
    case SampleType::UInt16:
        return 65535.0;
    case SampleType::Int16:
        return 32767.0;
    case SampleType::UInt32:
        return 4294967295.0;
    case SampleType::Half:
    case SampleType::Float:
        return 1.0;
    }
    return 1.0;
}

void VolumeSource::readByteSlices(int k0, int count, std::uint8_t* out) {
    const VolumeInfo& in = info();
    if (in.type != SampleType::UInt8)
        throw std::logic_error("readByteSlices() of a source whose samples are not 8-bit");
    const std::size_t n = std::size_t(in.channels) * in.sliceVoxels();
    std::vector<float> slice(n);
    for (int k = k0; k < k0 + count; ++k) {
        readSlices(k, 1, slice.data());
        std::uint8_t* to = out + std::size_t(k - k0) * n;
        for (std::size_t q = 0; q < n; ++q) {
            const float v = slice[q];
            if (!(v >= 0.f && v <= 255.f && v == std::floor(v)))
                throw std::logic_error("readByteSlices() of a source that delivers fractions");
            to[q] = std::uint8_t(v);
        }
    }
}

} // namespace scanvdb::io
