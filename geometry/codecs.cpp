// Loads libsddt_codecs.so on first use: see internal/codecs.hpp.
#include "codecs.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <string>
#include <vector>

#include "sddt/error.hpp"

#ifndef SDDT_CODECS_INSTALLED_PATH
#error "codecs.cpp needs SDDT_CODECS_INSTALLED_PATH (the module's path in the install tree)"
#endif

namespace sddt::geometry_internal {
namespace {

constexpr const char* kModuleFile = "libsddt_codecs.so";

// Where to look: beside the library this code is in (libsddt_geometry, in the build tree and
// the install tree alike), then the install tree's library directory, then the loader's own
// search (LD_LIBRARY_PATH, the cache).
std::vector<std::string> Candidates() {
  std::vector<std::string> paths;
  static const int anchor = 0;
  Dl_info info;
  if (::dladdr(&anchor, &info) != 0 && info.dli_fname != nullptr && info.dli_fname[0] == '/') {
    const std::filesystem::path dir = std::filesystem::path(info.dli_fname).parent_path();
    paths.push_back((dir / kModuleFile).lexically_normal().string());
  }
  // Once only, when geometry itself is the installed one.
  const std::string installed =
      std::filesystem::path(SDDT_CODECS_INSTALLED_PATH).lexically_normal().string();
  if (paths.empty() || paths.front() != installed) paths.push_back(installed);
  paths.push_back(kModuleFile);
  return paths;
}

const CodecTable* Load(std::string* why) {
  for (const std::string& path : Candidates()) {
    const bool bare = path.find('/') == std::string::npos;
    std::error_code error;
    if (!bare && !std::filesystem::exists(path, error)) {
      *why += "\n  " + path + ": " + (error ? error.message() : std::string("no such file"));
      continue;
    }
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* message = ::dlerror();
      *why += "\n  " + path + ": " + (message != nullptr ? message : "cannot be loaded");
      continue;
    }
    using TableFunction = const CodecTable* (*)();
    const auto table_function =
        reinterpret_cast<TableFunction>(::dlsym(handle, "sddt_codecs_table_v1"));
    const CodecTable* table = table_function != nullptr ? table_function() : nullptr;
    if (table == nullptr || table->abi_version != kCodecAbiVersion ||
        table->table_size != sizeof(CodecTable)) {
      *why += "\n  " + path + ": not this sddt's module (another version's table)";
      ::dlclose(handle);
      continue;
    }
    return table;  // the handle stays open for the process's lifetime
  }
  return nullptr;
}

}  // namespace

const CodecTable& Codecs() {
  static std::string why;
  static const CodecTable* const table = Load(&why);
  if (table == nullptr) {
    throw Error(std::string("cannot read or write image files: OpenCV's codecs module ") +
                kModuleFile + " could not be loaded (build the target sddt_codecs, or reinstall "
                "sddt, or set LD_LIBRARY_PATH to its library directory). Tried:" + why);
  }
  return *table;
}

}  // namespace sddt::geometry_internal
