#include "io/text_file.h"

#include "io/detail/atomic_write.h"

namespace breathcam {

void write_text_file(const std::string& path, const std::string& contents) {
  detail::atomic_write(path, contents);
}

}  // namespace breathcam
