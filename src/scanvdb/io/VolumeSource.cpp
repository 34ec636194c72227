#include <scanvdb/io/VolumeSource.h>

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

} // namespace scanvdb::io
