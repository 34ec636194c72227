#pragma once

/// @file Error.h
/// @brief The exception types scanvdb throws at construction and I/O boundaries.
///
/// Every message names the file (or other subject) first, then what is wrong, so that a front
/// end can print it as a single line: "scanvdb: FILE: what is wrong".
///
/// The library never names command-line flags: a bad setting is a ParameterError naming the
/// library's parameter (e.g. "eye", "spacing"); the CLI maps parameters to its flags when it
/// reports (tools/ErrorReport.cpp), and the viewer to its request fields.

#include <stdexcept>
#include <string>

namespace scanvdb {

class Error : public std::runtime_error {
public:
    /// @param subject the file or object the problem is about (may be empty)
    /// @param what    what is wrong, without a trailing period
    Error(const std::string& subject, const std::string& what)
        : std::runtime_error(subject.empty() ? what : subject + ": " + what), mSubject(subject),
          mWhat(what) {}
    const std::string& subject() const { return mSubject; }
    /// The message without its subject.
    const std::string& problem() const { return mWhat; }

private:
    std::string mSubject;
    std::string mWhat;
};

/// A setting outside what the library can honour, named as the library's option structs
/// spell it in lowerCamel (e.g. "eye", "isoRange", "spacing"). The subject is the parameter,
/// or the file the setting did not fit (a tile size that does not divide an image).
class ParameterError : public Error {
public:
    ParameterError(const std::string& parameter, const std::string& what)
        : Error(parameter, what), mParameter(parameter) {}
    ParameterError(const std::string& parameter, const std::string& what, const std::string& file)
        : Error(file, what), mParameter(parameter) {}
    const std::string& parameter() const { return mParameter; }

private:
    std::string mParameter;
};

/// An output that exists and that the caller did not allow to be replaced. The subject is the
/// output's path.
class OutputExistsError : public Error {
public:
    explicit OutputExistsError(const std::string& path) : Error(path, "already exists") {}
};

} // namespace scanvdb
