#pragma once

/// @file Memory.h
/// @brief Refusing work whose memory the machine cannot give, before allocating it.
///
/// A size read from a file header or a setting (an image's width, a render's size) can ask
/// for more memory than exists; without a check the run ends in std::bad_alloc after minutes
/// of swapping. The limit is the smallest of the machine's physical memory and the process's
/// address-space and data limits (ulimit -v, ulimit -d).

#include <cstdint>
#include <string>

namespace scanvdb::core {

/// The bytes this process may use at most (see the file comment).
std::uint64_t memoryLimitBytes();

/// "37.3 GiB".
std::string formatBytes(double bytes);

/// Throws unless @a bytes (an estimate; may be huge) fit in memoryLimitBytes(). The message
/// says "@a what needs N GiB, more than ...". With a @a parameter it is a ParameterError
/// naming it (and @a subject, when that is a file); otherwise an Error about @a subject.
void requireMemory(double bytes, const std::string& what, const std::string& subject,
                   const std::string& parameter = {});

} // namespace scanvdb::core
