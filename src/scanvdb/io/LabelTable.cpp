#include <scanvdb/io/LabelTable.h>

#include <scanvdb/core/Error.h>

#include <charconv>
#include <fstream>
#include <sstream>

namespace scanvdb::io {

namespace {

std::string trim(const std::string& s) {
    const auto b = s.find_first_not_of(" \t\r");
    if (b == std::string::npos)
        return {};
    return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

bool parseInt(const std::string& s, int& v) {
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

} // namespace

std::map<int, std::string> parseLabelTable(const std::string& text, const std::string& source) {
    std::map<int, std::string> out;
    std::istringstream in(text);
    std::string line;
    int number = 0;
    while (std::getline(in, line)) {
        ++number;
        line = trim(line);
        if (line.empty() || line[0] == '#')
            continue;
        const std::string where = "line " + std::to_string(number);
        std::string first, name;
        const auto comma = line.find(',');
        const auto quote = line.find('"');
        if (quote != std::string::npos) { // ITK-SNAP: the name is the quoted field
            const auto end = line.find('"', quote + 1);
            if (end == std::string::npos)
                throw Error(source, where + ": unterminated quoted name");
            name = line.substr(quote + 1, end - quote - 1);
            std::istringstream fields(line.substr(0, quote));
            fields >> first;
        } else if (comma != std::string::npos) { // CSV
            first = trim(line.substr(0, comma));
            std::string rest = line.substr(comma + 1);
            name = trim(rest.substr(0, rest.find(',')));
        } else { // FreeSurfer: value, name, colour
            std::istringstream fields(line);
            fields >> first >> name;
        }
        int value = 0;
        if (!parseInt(first, value)) {
            if (out.empty() && comma != std::string::npos)
                continue; // a CSV header
            throw Error(source, where + ": '" + first + "' is not an integer label value");
        }
        if (name.empty())
            throw Error(source, where + ": label " + std::to_string(value) + " has no name");
        if (!out.emplace(value, name).second)
            throw Error(source, where + ": label " + std::to_string(value) + " is named twice");
    }
    return out;
}

std::map<int, std::string> readLabelTable(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw Error(path, "cannot be opened");
    std::ostringstream text;
    text << in.rdbuf();
    return parseLabelTable(text.str(), path);
}

} // namespace scanvdb::io
