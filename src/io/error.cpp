#include "io/error.h"

namespace breathcam {

void fail(const std::string& where, const std::string& what) {
  throw Error(where + ": " + what);
}

}  // namespace breathcam
