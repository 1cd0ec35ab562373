// Where the project finds the third-party data it reads but never copies
// (../shared/data/README.md): $DDE_DATA_DIR, else the folder set at configure time.
#pragma once

#include <filesystem>

namespace dde {

std::filesystem::path dataDir();

}  // namespace dde
