/// @file HugePages.cpp
/// @brief Asks the executable's allocator, mimalloc, for 2 MiB pages before anything allocates.
///
/// The first write to a fresh 4 KiB page is a page fault. A first frame writes tens of
/// megabytes of fresh memory (the film, the block tables, the B-spline coefficients, the leaves
/// it decodes), and before main() the constructors of OpenImageIO's libraries fill tables of
/// their own. With transparent huge pages one fault brings in 2 MiB: docs/BENCHMARKS.md ("Huge
/// pages") measures a 512x512 render of the MRI head a fifth faster from process start to PNG.
/// Where the kernel keeps transparent huge pages off the advice changes nothing.
///
/// The option must be set before the first allocation of those constructors, which run before
/// main() and before any constructor of this executable: only an entry of an executable's
/// .preinit_array runs earlier. A MIMALLOC_LARGE_OS_PAGES in the environment is left to
/// mimalloc, so that `MIMALLOC_LARGE_OS_PAGES=0` turns the huge pages off.
///
/// Built only with SCANVDB_ALLOCATOR=mimalloc (CMakeLists.txt); the sanitizer build keeps
/// glibc's malloc, which AddressSanitizer replaces.

#ifdef SCANVDB_USE_MIMALLOC

#include <mimalloc.h>

#include <cstring>

namespace {

void askForHugePages(int, char**, char** envp) {
    constexpr char kName[] = "MIMALLOC_LARGE_OS_PAGES=";
    for (char** e = envp; e && *e; ++e)
        if (std::strncmp(*e, kName, sizeof(kName) - 1) == 0)
            return;
    mi_option_set(mi_option_large_os_pages, 1);
}

} // namespace

__attribute__((section(".preinit_array"),
               used)) void (*const kAskForHugePages)(int, char**, char**) = askForHugePages;

#endif
