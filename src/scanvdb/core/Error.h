#pragma once

/// @file Error.h
/// @brief The one exception type scanvdb throws at construction and I/O boundaries.
///
/// Every message names the file (or other subject) first, then what is wrong, so that the CLI
/// can print it as a single line: "scanvdb: FILE: what is wrong".

#include <stdexcept>
#include <string>

namespace scanvdb {

class Error : public std::runtime_error {
public:
    /// @param subject the file or object the problem is about (may be empty)
    /// @param what    what is wrong, without a trailing period
    Error(const std::string& subject, const std::string& what)
        : std::runtime_error(subject.empty() ? what : subject + ": " + what), mSubject(subject)
    {
    }
    const std::string& subject() const { return mSubject; }

private:
    std::string mSubject;
};

} // namespace scanvdb
