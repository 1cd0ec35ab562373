#include "framework/paths.h"

#include <cstdlib>

namespace dde {

std::filesystem::path dataDir() {
  if (const char* fromEnv = std::getenv("DDE_DATA_DIR"); fromEnv && *fromEnv) return fromEnv;
  return DDE_DEFAULT_DATA_DIR;
}

}  // namespace dde
