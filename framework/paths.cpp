#include "framework/paths.h"

#include <dlfcn.h>

#include <cstdlib>

namespace dde {

namespace fs = std::filesystem;

fs::path dataDir() {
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

namespace {

// <prefix>/share/dde when this code was loaded from an installed libdde (<prefix>/lib/libdde.so,
// <prefix>/lib/<multiarch>/libdde.so) or dde (<prefix>/bin/dde); empty in a build tree.
fs::path installedShare() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&installedShare), &info) == 0 || !info.dli_fname) return {};
  std::error_code error;
  fs::path folder = fs::canonical(info.dli_fname, error).parent_path();
  if (error) return {};
  for (int up = 0; up < 2 && folder.has_parent_path(); ++up) {
    folder = folder.parent_path();
    if (fs::is_regular_file(folder / "share" / "dde" / "graphs" / "embedded.yaml", error)) return folder / "share" / "dde";
  }
  return {};
}

}  // namespace

fs::path findResource(const fs::path& path) {
  std::error_code error;
  if (path.empty() || path.is_absolute() || fs::exists(path, error)) return path;
  // An installed program reads only what was installed with it.
  static const fs::path installed = installedShare();
  const fs::path root = installed.empty() ? fs::path(DDE_SOURCE_ROOT) : installed;
  return fs::exists(root / path, error) ? root / path : path;
}

}  // namespace dde
