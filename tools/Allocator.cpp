/// @file Allocator.cpp
/// @brief The executable's allocator, mimalloc: 2 MiB pages asked for before anything
/// allocates, and an operator new that reports running out of memory as std::bad_alloc.
///
/// Huge pages. The first write to a fresh 4 KiB page is a page fault. A first frame writes
/// tens of megabytes of fresh memory (the film, the block tables, the B-spline coefficients,
/// the leaves it decodes), and before main() the constructors of OpenImageIO's libraries fill
/// tables of their own. With transparent huge pages one fault brings in 2 MiB:
/// docs/BENCHMARKS.md ("Huge pages") measures a 512x512 render of the MRI head a fifth faster
/// from process start to PNG. Where the kernel keeps transparent huge pages off the advice
/// changes nothing.
///
/// The option must be set before the first allocation of those constructors, which run before
/// main() and before any constructor of this executable: only an entry of an executable's
/// .preinit_array runs earlier. A MIMALLOC_LARGE_OS_PAGES in the environment is left to
/// mimalloc, so that `MIMALLOC_LARGE_OS_PAGES=0` turns the huge pages off.
///
/// Out of memory. mimalloc's own operator new is C: when an allocation fails it calls abort()
/// (its new-handler lookup binds to its own weak stub, so std::set_new_handler does not reach
/// it), which ends the run with no message. The operators here, defined in the executable and
/// so found first by every library, throw std::bad_alloc instead: the run ends in one line and
/// leaves no temporary (tools/ErrorReport.cpp words it).
///
/// Built only with SCANVDB_ALLOCATOR=mimalloc (CMakeLists.txt); the sanitizer build keeps
/// glibc's malloc, which AddressSanitizer replaces.

#ifdef SCANVDB_USE_MIMALLOC

#include <mimalloc.h>

#include <cstddef>
#include <cstring>
#include <new>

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

namespace {

void* allocate(std::size_t n) {
    if (void* p = mi_malloc(n))
        return p;
    throw std::bad_alloc();
}

void* allocateAligned(std::size_t n, std::align_val_t a) {
    if (void* p = mi_malloc_aligned(n, std::size_t(a)))
        return p;
    throw std::bad_alloc();
}

} // namespace

void* operator new(std::size_t n) {
    return allocate(n);
}
void* operator new[](std::size_t n) {
    return allocate(n);
}
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
    return mi_malloc(n);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
    return mi_malloc(n);
}
void* operator new(std::size_t n, std::align_val_t a) {
    return allocateAligned(n, a);
}
void* operator new[](std::size_t n, std::align_val_t a) {
    return allocateAligned(n, a);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
    return mi_malloc_aligned(n, std::size_t(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
    return mi_malloc_aligned(n, std::size_t(a));
}
void operator delete(void* p) noexcept {
    mi_free(p);
}
void operator delete[](void* p) noexcept {
    mi_free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    mi_free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
    mi_free(p);
}
void operator delete(void* p, const std::nothrow_t&) noexcept {
    mi_free(p);
}
void operator delete[](void* p, const std::nothrow_t&) noexcept {
    mi_free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
    mi_free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
    mi_free(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
    mi_free(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
    mi_free(p);
}
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
    mi_free(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
    mi_free(p);
}

#endif
