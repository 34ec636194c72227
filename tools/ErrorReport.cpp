#include "ErrorReport.h"

#include <scanvdb/core/Error.h>

#include <cstdio>
#include <new>
#include <stdexcept>
#include <utility>

namespace scanvdb::cli {

namespace {

/// Library parameter -> flag, for every parameter whose name differs from its flag or that
/// a flag sets at all. Parameters missing here are printed as they are.
constexpr std::pair<const char*, const char*> kFlags[] = {
    {"width", "--size"},
    {"height", "--size"},
    {"zoom", "--zoom"},
    {"fovDeg", "--fov"},
    {"frame", "--frame"},
    {"eye", "--eye"},
    {"elevationDeg", "--elevation"},
    {"up", "--up"},
    {"mode", "--mode"},
    {"axis", "--axis"},
    {"index", "--index"},
    {"at", "--at"},
    {"frames", "--frames"},
    {"frameRange", "--only"},
    {"slab", "--slab"},
    {"sweep", "--sweep"},
    {"adaptivity", "--adaptivity"},
    {"spacing", "--spacing"},
    {"origin", "--origin"},
    {"halo", "--halo"},
    {"isoRange", "--iso-range"},
    {"channel", "--channel"},
    {"compression", "--compression"},
    {"type", "--type"},
    {"endian", "--endian"},
    {"headerBytes", "--header-bytes"},
    {"valueMapping", "--scale/--offset"},
    {"filter", "--filter"},
    {"refine", "--refine"},
    {"gradient", "--gradient"},
    {"mosaic", "--tile WxH or --tiles COLSxROWS"},
    {"raw", "--raw X,Y,Z"},
    {"levelSet", "--levelset"},
    {"levelSetIso", "--levelset"},
    {"meshIso", "--mesh-iso"},
    {"upAxis", "--up"},
    {"projection", "--camera"},
    {"port", "--port"},
    {"series", "--series"},
    {"window", "--window"},
    {"level", "--lod"},
    {"volume", "--volume T"},
    {"worldFrame", "--world"},
    {"indexToWorld", "the input's geometry"},
};

} // namespace

std::string flagForParameter(const std::string& parameter) {
    for (const auto& [name, flag] : kFlags)
        if (parameter == name)
            return flag;
    return parameter;
}

namespace {

/// @a text with its control characters (a newline, a raw byte of a binary file quoted in a
/// message) written as \xNN, so that an error stays one printable line.
std::string printable(const std::string& text) {
    std::string out;
    for (const char c : text) {
        const auto u = static_cast<unsigned char>(c);
        if (u < 0x20 || u == 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof(buf), "\\x%02x", u);
            out += buf;
        } else {
            out += c;
        }
    }
    return out;
}

std::string describe(const std::exception& e) {
    if (const auto* p = dynamic_cast<const ParameterError*>(&e)) {
        const std::string flag = flagForParameter(p->parameter());
        if (p->subject() == p->parameter())
            return flag + ": " + p->problem();
        return p->subject() + ": " + p->problem() + " (" + flag + ")";
    }
    if (const auto* x = dynamic_cast<const OutputExistsError*>(&e))
        return x->subject() + ": " + x->problem() + " (use --force to overwrite)";
    if (dynamic_cast<const Error*>(&e))
        return e.what();
    // Library and standard exceptions name no file and no option: say what happened in words
    // (a bare "std::bad_alloc" tells a user nothing).
    if (dynamic_cast<const std::bad_alloc*>(&e))
        return "out of memory: the run needed more memory than this machine (or its limits) "
               "allows; try a smaller --size, fewer voxels (--threshold, --iso-range) or a "
               "smaller region";
    if (dynamic_cast<const std::length_error*>(&e) || dynamic_cast<const std::out_of_range*>(&e))
        return std::string("internal error: a size or index out of range (") + e.what() + ")";
    return std::string("internal error: ") + e.what();
}

} // namespace

std::string describeError(const std::exception& e) {
    return printable(describe(e));
}

} // namespace scanvdb::cli
