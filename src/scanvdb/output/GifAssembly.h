#pragma once

/// @file GifAssembly.h
/// @brief An animated GIF made from numbered frame files, e.g. the parts of an animation
/// rendered apart (`render --frames N --only A-B`).

#include <string>
#include <vector>

namespace scanvdb::core {
class OutputSet;
} // namespace scanvdb::core

namespace scanvdb::output {

/// Writes @a frames (picture files, in the order given) as one animated GIF @a path (claimed
/// in @a outputs, which the caller commits) at @a fps frames per second. 8-bit frames (.png, .jpg)
/// give their RGB as stored; float frames (.exr, .tif) are display encoded as writeImage() encodes
/// them. Either way the GIF holds the bytes that `render -o anim.gif` writes for the same films.
/// Throws scanvdb::Error naming the frame file that is missing, unreadable, truncated, or of
/// another size than the first.
void assembleGif(core::OutputSet& outputs, const std::string& path,
                 const std::vector<std::string>& frames, int fps);

} // namespace scanvdb::output
