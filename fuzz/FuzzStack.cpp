/// Stack listing: the input is a list of file names (one per line) made in a directory;
/// listStackFiles() must return exactly the visible image files among them, each once, in
/// an order that naturalLess() sorts, and naturalLess() must be a strict weak order (what
/// std::sort needs: a broken order is undefined behaviour there).

#include "FuzzSupport.h"

#include <scanvdb/core/Error.h>
#include <scanvdb/io/StackReader.h>

#include <algorithm>
#include <fstream>
#include <set>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using namespace scanvdb;
    namespace fs = std::filesystem;
    const fs::path dir = fuzz::scratchDir() / "stack";
    std::error_code ec;
    fs::remove_all(dir, ec);
    fs::create_directories(dir);
    std::set<std::string> names;
    std::string name;
    for (std::size_t i = 0; i <= size && names.size() < 32; ++i) {
        const char c = i < size ? char(data[i]) : '\n';
        if (c != '\n') {
            if (name.size() < 64)
                name += (c == '/' || c == '\0') ? '_' : c;
            continue;
        }
        if (!name.empty() && name != "." && name != "..")
            names.insert(name);
        name.clear();
    }
    for (const auto& n : names)
        std::ofstream(dir / n).put('x');

    const std::vector<std::string> all(names.begin(), names.end());
    for (const auto& a : all) {
        if (io::naturalLess(a, a))
            std::abort(); // irreflexive
        for (const auto& b : all) {
            if (io::naturalLess(a, b) && io::naturalLess(b, a))
                std::abort();         // asymmetric
            for (const auto& c : all) // transitive
                if (io::naturalLess(a, b) && io::naturalLess(b, c) && !io::naturalLess(a, c))
                    std::abort();
        }
    }
    std::vector<std::string> listed;
    try {
        listed = io::listStackFiles({dir.string()});
    } catch (const Error&) {
        return 0;
    }
    std::set<std::string> seen;
    for (std::size_t i = 0; i < listed.size(); ++i) {
        const std::string file = fs::path(listed[i]).filename().string();
        if (!names.count(file) || !seen.insert(file).second || file[0] == '.')
            std::abort();
        if (i > 0 && io::naturalLess(fs::path(listed[i]).filename().string(),
                                     fs::path(listed[i - 1]).filename().string()))
            std::abort();
    }
    return 0;
}
