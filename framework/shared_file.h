// One copy of a read-only file's contents for every node that names it: the face model or a
// regressor named by several nodes of a graph is loaded once, and freed when the last node
// holding it closes.
//
//   std::shared_ptr<const FaceModel> model = sharedFile<FaceModel>(path, &FaceModel::load);
//
// A file is known by its canonical path, size and modification time, so a file rewritten
// between two loads (a model just retrained) is loaded afresh. Thread-safe; a loader that
// throws leaves nothing behind.
#pragma once

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <system_error>
#include <tuple>
#include <typeindex>

#include "framework/paths.h"

namespace dde {

namespace detail {
struct SharedFileKey {
  std::type_index type;
  std::string path;
  std::uintmax_t size;
  std::filesystem::file_time_type modified;
  bool operator<(const SharedFileKey& other) const {
    return std::tie(type, path, size, modified) < std::tie(other.type, other.path, other.size, other.modified);
  }
};
struct SharedFiles {
  std::mutex mutex;
  std::map<SharedFileKey, std::weak_ptr<const void>> loaded;
};
inline SharedFiles& sharedFiles() {
  static SharedFiles files;
  return files;
}
}  // namespace detail

template <class T>
std::shared_ptr<const T> sharedFile(const std::filesystem::path& file,
                                    const std::function<T(const std::filesystem::path&)>& load) {
  std::error_code error;
  const auto canonical = std::filesystem::canonical(findResource(file), error);
  // A file that cannot be looked at is the loader's to report, in its own words.
  if (error) return std::make_shared<const T>(load(file));
  const detail::SharedFileKey key{typeid(T), canonical.string(), std::filesystem::file_size(canonical, error),
                                  std::filesystem::last_write_time(canonical, error)};
  auto& files = detail::sharedFiles();
  std::lock_guard lock(files.mutex);  // held while loading: a second node waits for the first's copy
  if (auto held = files.loaded[key].lock()) return std::static_pointer_cast<const T>(held);
  auto fresh = std::make_shared<const T>(load(file));
  std::erase_if(files.loaded, [](const auto& entry) { return entry.second.expired(); });
  files.loaded[key] = fresh;
  return fresh;
}

}  // namespace dde
