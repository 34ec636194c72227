#pragma once

/// @file MappingFault.h
/// @brief A read through a file mapping past the file's end (the file was truncated or
/// rewritten in place by another program while it was mapped) ends the run with one line
/// naming the file, instead of a bus error.
///
/// scanvdb maps its inputs: the .vdb checks and checksum walk a MappedFile, and OpenVDB's
/// delayed loading decodes leaves from its own mapping of the .vdb while a render or the viewer
/// runs. The kernel answers a read of a mapped page that no longer has file behind it with
/// SIGBUS, which would otherwise kill the process with no word of why.

namespace scanvdb::core {

/// Installs a SIGBUS handler (once; later calls change nothing). On a fault with a file behind
/// its address (found in /proc/self/maps), it removes the temporaries of every live OutputSet,
/// writes "@a program: FILE: the file became shorter while it was being read (another program
/// truncated or rewrote it in place)" and a newline to stderr, and ends the process with exit
/// status 1. Any other SIGBUS gets the default action (the process dies of the signal).
/// @param program the prefix of the line; the pointer must stay valid for the whole run.
/// @warning The handler runs on the faulting thread and ends the whole process from there: no
/// destructor runs, which is what the output rules need (a failed run leaves no output).
void installMappingFaultReport(const char* program);

} // namespace scanvdb::core
