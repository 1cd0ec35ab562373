#include "framework/paths.h"

#include <cstdlib>

namespace dde {

std::filesystem::path dataDir() {
  if (const char* fromEnv = std::getenv("DDE_DATA_DIR"); fromEnv && *fromEnv) return fromEnv;
  return DDE_DEFAULT_DATA_DIR;
}

std::string expandDataDir(std::string path) {
  static const std::string variable = "${DDE_DATA_DIR}";
  const std::string dir = dataDir().string();
  for (auto at = path.find(variable); at != std::string::npos; at = path.find(variable, at + dir.size()))
    path.replace(at, variable.size(), dir);
  return path;
}

}  // namespace dde
