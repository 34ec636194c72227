#pragma once

/// @file LabelTable.h
/// @brief Names of segmentation labels, from the lookup tables segmentation tools write.
///
/// One reader for three layouts, told apart per line: an ITK-SNAP label description
/// (`IDX R G B A VIS MSH "NAME"`), a FreeSurfer colour table (`IDX NAME R G B A`) and a CSV of
/// `value,name`. Blank lines and lines starting with '#' are skipped; so is a CSV header whose
/// first field is not an integer.

#include <map>
#include <string>

namespace scanvdb::io {

/// Label value -> name. Throws scanvdb::Error naming the file and line on a line it cannot
/// read, a repeated value or an empty name.
std::map<int, std::string> readLabelTable(const std::string& path);

/// Parses one table from text (what readLabelTable reads); @a source names it in errors.
std::map<int, std::string> parseLabelTable(const std::string& text, const std::string& source);

} // namespace scanvdb::io
