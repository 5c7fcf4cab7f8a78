#pragma once
/// Writing whole text files (reports, plots) so that readers never see half a file.
#include <string>

namespace breathcam {

/// Writes `contents` to a temporary file beside `path`, then renames it over
/// `path`. Throws Error naming the path on failure.
void write_text_file(const std::string& path, const std::string& contents);

}  // namespace breathcam
